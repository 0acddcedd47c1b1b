//! `pdimpact bench`: directed bond updates per second of the force evaluation and of whole steps.

use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use super::{load_case, sim_error, CaseArgs, CliError};
use crate::config::Scenario;
use crate::model::{Body, Constants};
use crate::sim::{observe, stability, PhaseTimes, SimError, Simulation};

/// Arguments of `pdimpact bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Steps to time (after the warm-up steps).
    #[arg(long, default_value_t = 300)]
    pub steps: u64,
    /// Untimed steps before the timed ones (e.g. 1000 to time the damaged plate after perforation).
    #[arg(long, default_value_t = 20)]
    pub warmup: u64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// What `bench --json` prints.
#[derive(Debug, Serialize)]
pub struct BenchReport {
    pub preset: String,
    pub nodes: usize,
    pub directed_bonds: usize,
    pub threads: usize,
    pub steps: u64,
    /// Wall time of the timed whole steps (s).
    pub wall_time_s: f64,
    /// Directed bond evaluations per second over whole steps (integrator, contact, projectile included).
    pub bond_updates_per_s: f64,
    /// The same per thread.
    pub bond_updates_per_s_per_thread: f64,
    /// Directed bond evaluations per second of the force evaluation alone (bonds + short-range contact).
    pub force_bond_updates_per_s: f64,
    pub force_bond_updates_per_s_per_thread: f64,
    /// Updates of the short-range contact list during the timed steps.
    pub neighbour_list_builds: u64,
    /// Nodes re-binned (given a new list) by those updates, summed over the updates.
    pub neighbour_list_rebinned_nodes: u64,
    /// CPU time of the process over the timed whole steps (s): with one thread, robust against other
    /// jobs on a shared machine, unlike `wall_time_s`.
    pub cpu_time_s: f64,
    /// Directed bond evaluations per CPU second over the timed whole steps.
    pub bond_updates_per_cpu_s: f64,
    /// Wall time of each phase over the timed whole steps (s).
    pub phases: PhaseTimes,
    /// Wall time of one sample of the observers (energies, damaged areas; what `run` does every
    /// `output.sample_every` steps), averaged (ms).
    pub observers_ms: f64,
    /// Wall time of one full snapshot (every map, as the explorer gets it), averaged (ms).
    pub snapshot_ms: f64,
    /// Wall time of the whole setup before the first step (s): `body_s + stability_s + start_s`.
    pub setup_s: f64,
    /// Building the body: lattice, bond runs, families, clamp (s).
    pub body_s: f64,
    /// Finding ω_max (s).
    pub stability_s: f64,
    /// The rest of the start: state, projectile, first contact list (s).
    pub start_s: f64,
    /// How ω_max was found (`sim::stability::OMEGA_MAX_METHOD`).
    pub omega_max_method: &'static str,
    /// Bytes per bond held by the bond set and the per-bond state (`BondSet::bytes_per_bond`).
    pub bytes_per_bond: f64,
    /// Memory of the run's data structures and of the process.
    pub memory: MemoryReport,
}

/// Bytes held by the data structures (from their lengths) and the process's resident set (measured).
#[derive(Debug, Serialize)]
pub struct MemoryReport {
    /// `Body::heap_bytes`: lattice and bond set.
    pub body_bytes: usize,
    /// The simulation state's arrays: per-node positions, velocities, forces, β, counts, energies, and
    /// the per-bond intact flags.
    pub state_bytes: usize,
    /// `NeighbourList::heap_bytes`: the short-range contact candidates and their binned positions.
    pub contact_list_bytes: usize,
    /// Resident set after building the body (kB, `VmRSS`).
    pub rss_after_body_kb: Option<u64>,
    /// Resident set once the simulation is set up (kB).
    pub rss_after_setup_kb: Option<u64>,
    /// Peak resident set of the process at the end of the bench (kB, `VmHWM`).
    pub peak_rss_kb: Option<u64>,
}

/// A field of `/proc/self/status` in kB (Linux), `None` where it cannot be read.
fn proc_status_kb(field: &str) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with(field))?;
    line[field.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}

/// CPU time of this process (s).
fn process_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_PROCESS_CPUTIME_ID is always available on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn minus(a: PhaseTimes, b: PhaseTimes) -> PhaseTimes {
    PhaseTimes {
        bonds_s: a.bonds_s - b.bonds_s,
        contact_s: a.contact_s - b.contact_s,
        contact_rebuild_s: a.contact_rebuild_s - b.contact_rebuild_s,
        projectile_s: a.projectile_s - b.projectile_s,
        integration_s: a.integration_s - b.integration_s,
    }
}

/// Wall times of the setup's parts (s).
struct SetupTimes {
    body_s: f64,
    stability_s: f64,
    start_s: f64,
    rss_after_body_kb: Option<u64>,
    rss_after_setup_kb: Option<u64>,
}

/// [`Simulation::new`] in its three parts, each timed: the body, ω_max, the rest of the start.
fn timed_setup(
    scenario: &Scenario,
    threads: Option<usize>,
) -> Result<(Simulation, SetupTimes), CliError> {
    let err = |e: SimError| sim_error(scenario, e);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or_else(rayon::current_num_threads).max(1))
        .build()
        .map_err(|e| err(SimError::Threads(e.to_string())))?;
    let t = Instant::now();
    let body = pool
        .install(|| Body::build(scenario))
        .map_err(|e| err(e.into()))?;
    let body_s = t.elapsed().as_secs_f64();
    let rss_after_body_kb = proc_status_kb("VmRSS:");
    let t = Instant::now();
    let omega = pool.install(|| stability::omega_max(&body));
    let stability_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let sim = Simulation::reusing(Arc::new(body), omega, scenario, threads).map_err(err)?;
    let start_s = t.elapsed().as_secs_f64();
    Ok((
        sim,
        SetupTimes {
            body_s,
            stability_s,
            start_s,
            rss_after_body_kb,
            rss_after_setup_kb: proc_status_kb("VmRSS:"),
        },
    ))
}

/// Run the benchmark and print it.
pub fn bench(args: &BenchArgs) -> Result<(), CliError> {
    let scenario = load_case(&args.case)?;
    let (mut sim, setup) = timed_setup(&scenario, args.case.threads)?;
    let directed = sim.body().bonds.directed;
    for _ in 0..args.warmup {
        sim.step().map_err(|e| CliError::Runtime(e.into()))?;
    }
    let steps = args.steps.max(1);
    let builds_before = sim.contact().map_or(0, |(_, l)| l.builds);
    let rebinned_before = sim.contact().map_or(0, |(_, l)| l.rebinned);
    let phases_before = sim.phase_times();
    let cpu0 = process_cpu_s();
    let t = Instant::now();
    for _ in 0..steps {
        sim.step().map_err(|e| CliError::Runtime(e.into()))?;
    }
    let wall = t.elapsed().as_secs_f64();
    let cpu = process_cpu_s() - cpu0;
    let phases = minus(sim.phase_times(), phases_before);
    let builds_after = sim.contact().map_or(0, |(_, l)| l.builds);
    let rebinned_after = sim.contact().map_or(0, |(_, l)| l.rebinned);
    let reps = 10;
    let t = Instant::now();
    let mut history = Vec::with_capacity(reps);
    for _ in 0..reps {
        history.push(observe::sample(&sim));
    }
    let observers_ms = t.elapsed().as_secs_f64() * 1e3 / reps as f64;
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(observe::snapshot(&sim, 0, &history));
    }
    let snapshot_ms = t.elapsed().as_secs_f64() * 1e3 / reps as f64;
    let t = Instant::now();
    for _ in 0..steps {
        sim.evaluate_forces();
    }
    let force_wall = t.elapsed().as_secs_f64();
    let threads = sim.threads();
    let per_s = steps as f64 * directed as f64 / wall;
    let force_per_s = steps as f64 * directed as f64 / force_wall;
    let report = BenchReport {
        preset: scenario.name.clone(),
        nodes: sim.body().nodes(),
        directed_bonds: directed,
        threads,
        steps,
        wall_time_s: wall,
        bond_updates_per_s: per_s,
        bond_updates_per_s_per_thread: per_s / threads as f64,
        force_bond_updates_per_s: force_per_s,
        force_bond_updates_per_s_per_thread: force_per_s / threads as f64,
        neighbour_list_builds: builds_after - builds_before,
        neighbour_list_rebinned_nodes: rebinned_after - rebinned_before,
        cpu_time_s: cpu,
        bond_updates_per_cpu_s: steps as f64 * directed as f64 / cpu,
        phases,
        observers_ms,
        snapshot_ms,
        setup_s: setup.body_s + setup.stability_s + setup.start_s,
        body_s: setup.body_s,
        stability_s: setup.stability_s,
        start_s: setup.start_s,
        omega_max_method: stability::OMEGA_MAX_METHOD,
        bytes_per_bond: sim.body().bonds.bytes_per_bond(),
        memory: MemoryReport {
            body_bytes: sim.body().heap_bytes(),
            state_bytes: sim.state().heap_bytes(),
            contact_list_bytes: sim.contact_list_bytes(),
            rss_after_body_kb: setup.rss_after_body_kb,
            rss_after_setup_kb: setup.rss_after_setup_kb,
            peak_rss_kb: proc_status_kb("VmHWM:"),
        },
    };
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Runtime(e.into()))?
        );
    } else {
        println!("{}", report.text());
    }
    Ok(())
}

impl BenchReport {
    /// The report as `pdimpact bench` prints it without `--json`.
    fn text(&self) -> String {
        let p = &self.phases;
        format!(
            "{}: {} nodes, {} directed bonds, {} threads, {} steps in {:.3} s\n  whole step: {:.3e} bond updates/s ({:.3e} per thread), {:.1} steps/s\n  force evaluation: {:.3e} bond updates/s ({:.3e} per thread)\n  contact list updates: {} ({} nodes re-binned)\n  phases (s): bonds {:.3}, contact {:.3} (list updates {:.3}), projectile {:.3}, integration {:.3}; observers {:.2} ms/sample, snapshot {:.2} ms\n  setup (s): {:.3} (body {:.3}, ω_max {:.3} by {}, start {:.3}); {:.1} bytes per bond",
            self.preset,
            self.nodes,
            self.directed_bonds,
            self.threads,
            self.steps,
            self.wall_time_s,
            self.bond_updates_per_s,
            self.bond_updates_per_s_per_thread,
            self.steps as f64 / self.wall_time_s,
            self.force_bond_updates_per_s,
            self.force_bond_updates_per_s_per_thread,
            self.neighbour_list_builds,
            self.neighbour_list_rebinned_nodes,
            p.bonds_s,
            p.contact_s,
            p.contact_rebuild_s,
            p.projectile_s,
            p.integration_s,
            self.observers_ms,
            self.snapshot_ms,
            self.setup_s,
            self.body_s,
            self.stability_s,
            self.omega_max_method,
            self.start_s,
            self.bytes_per_bond
        )
    }
}

/// Text of `presets show NAME --derived`: constants with units and equation numbers, stable step,
/// node and bond counts per family.
pub fn derived_text(scenario: &Scenario) -> Result<String, CliError> {
    let sim = Simulation::new(scenario, None).map_err(|e| sim_error(scenario, e))?;
    let body = &sim.body();
    let mut s = String::from("\n# derived\n");
    match &body.constants {
        Constants::Isotropic(k) => {
            s += &format!(
                "micromodulus c = 18K/(πδ⁴)             {:.6e} N/m⁶\n",
                k.micromodulus
            );
            s += &format!(
                "critical stretch s00 (Eq. 5)           {:.6}\n",
                k.critical_stretch
            );
            s += &format!("alpha (Eq. 6)                          {}\n", k.alpha);
        }
        Constants::Laminate(k) => {
            s += &format!(
                "matrix micromodulus cm (Eq. 16)        {:.6e} N/m⁶\n",
                k.matrix_micromodulus
            );
            s += &format!(
                "fibre micromodulus cf(0°/90°) (Eq. 16) {:.6e} N/m⁶\n",
                k.fiber_micromodulus_0
            );
            s += &format!(
                "fibre micromodulus cf(±45°) (Eq. 16)   {:.6e} N/m⁶\n",
                k.fiber_micromodulus_45
            );
            s += &format!(
                "interlayer micromodulus cin (Eq. 22)   {:.6e} N/m⁶\n",
                k.interlayer_micromodulus
            );
            s += &format!(
                "fibre critical stretch sf (Eq. 17)     {:.6}\n",
                k.fiber_critical_stretch
            );
            s += &format!(
                "matrix critical stretch sm (Eq. 17)    {:.6}\n",
                k.matrix_critical_stretch
            );
            s += &format!(
                "interlayer critical stretch sin (Eq. 23) {:.6}\n",
                k.interlayer_critical_stretch
            );
            s += &format!("alpha (Eq. 6)                          {}\n", k.alpha);
        }
    }
    let st = &sim.stability;
    s += &format!(
        "omega_max (dispersion bound)           {:.6e} rad/s\n",
        st.omega_max_rad_s
    );
    s += &format!("zeta = χ ω_max / 2                     {:.6}\n", st.zeta);
    s += &format!(
        "dt_crit (damped)                       {:.6e} s\n",
        st.dt_crit_s
    );
    s += &format!(
        "dt Eq. 14                              {:.6e} s\n",
        st.dt_eq14_s
    );
    s += &format!(
        "dt_s (preset)                          {:.6e} s ({:.2} × dt_crit)\n",
        sim.dt_s(),
        sim.dt_s() / st.dt_crit_s
    );
    s += &format!("nodes                                  {}\n", body.nodes());
    s += &format!(
        "clamped nodes                          {}\n",
        body.lattice.clamped_count()
    );
    s += &format!(
        "bonds (each once)                      {}\n",
        body.bonds.undirected()
    );
    let mut per_family: Vec<(String, usize)> = Vec::new();
    for run in &body.bonds.runs {
        let name = body.bonds.families[run.family as usize]
            .kind
            .name()
            .to_string();
        match per_family.iter_mut().find(|(n, _)| *n == name) {
            Some(e) => e.1 += run.len as usize,
            None => per_family.push((name, run.len as usize)),
        }
    }
    for (name, n) in per_family {
        s += &format!("  {name:<36} {n} bonds\n");
    }
    Ok(s)
}
