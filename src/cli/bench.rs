//! `pdimpact bench`: directed bond updates per second of the force evaluation and of whole steps.

use std::time::Instant;

use serde::Serialize;

use super::{load_case, sim_error, CaseArgs, CliError};
use crate::config::Scenario;
use crate::model::Constants;
use crate::sim::Simulation;

/// Arguments of `pdimpact bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Steps to time (after 20 warm-up steps).
    #[arg(long, default_value_t = 300)]
    pub steps: u64,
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
    /// Rebuilds of the short-range contact list during the timed steps.
    pub neighbour_list_builds: u64,
}

/// Run the benchmark and print it.
pub fn bench(args: &BenchArgs) -> Result<(), CliError> {
    let scenario = load_case(&args.case)?;
    let mut sim =
        Simulation::new(&scenario, args.case.threads).map_err(|e| sim_error(&scenario, e))?;
    let directed = sim.body.bonds.directed;
    let warm = 20;
    for _ in 0..warm {
        sim.step().map_err(|e| CliError::Runtime(e.into()))?;
    }
    let steps = args.steps.max(1);
    let builds_before = sim.contact().map_or(0, |(_, l)| l.builds);
    let t = Instant::now();
    for _ in 0..steps {
        sim.step().map_err(|e| CliError::Runtime(e.into()))?;
    }
    let wall = t.elapsed().as_secs_f64();
    let builds_after = sim.contact().map_or(0, |(_, l)| l.builds);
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
        nodes: sim.body.nodes(),
        directed_bonds: directed,
        threads,
        steps,
        wall_time_s: wall,
        bond_updates_per_s: per_s,
        bond_updates_per_s_per_thread: per_s / threads as f64,
        force_bond_updates_per_s: force_per_s,
        force_bond_updates_per_s_per_thread: force_per_s / threads as f64,
        neighbour_list_builds: builds_after - builds_before,
    };
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Runtime(e.into()))?
        );
    } else {
        println!(
            "{}: {} nodes, {} directed bonds, {} threads, {} steps in {:.3} s\n  whole step: {:.3e} bond updates/s ({:.3e} per thread), {:.1} steps/s\n  force evaluation: {:.3e} bond updates/s ({:.3e} per thread)\n  contact list rebuilds: {}",
            report.preset,
            report.nodes,
            directed,
            threads,
            steps,
            wall,
            per_s,
            report.bond_updates_per_s_per_thread,
            steps as f64 / wall,
            force_per_s,
            report.force_bond_updates_per_s_per_thread,
            report.neighbour_list_builds
        );
    }
    Ok(())
}

/// Text of `presets show NAME --derived`: constants with units and equation numbers, stable step,
/// node and bond counts per family.
pub fn derived_text(scenario: &Scenario) -> Result<String, CliError> {
    let sim = Simulation::new(scenario, None).map_err(|e| sim_error(scenario, e))?;
    let body = &sim.body;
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
        "omega_max (power iteration)            {:.6e} rad/s\n",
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
