//! The fifteen statements of the paper (Sun & Huang 2016; docs/MODEL.md §9, issues 8 and 20) and the rule
//! that decides each one from measured numbers. The rules are the same for every hypothesis: a hypothesis
//! changes the runs, never the rules. docs/PAPER-STUDY.md gives the same rules in prose, and lists every
//! change made to them with its effect on every card.
//!
//! The rules read only an [`Evidence`]: the numbers measured from the runs (`evidence.json`, committed
//! beside every scorecard), so a scorecard is recomputed from its evidence without a run, and
//! [`version`] (a digest of the rule table below, thresholds included) names the rules that decided it.
//!
//! Conventions of every rule:
//! - "damaged" means an area of at least [`A_MIN`] = 1 mm² (four lattice cells at a = 0.5 mm), "not
//!   damaged" less than that;
//! - "centre" is r < R − 2δ, "edge" the edge slice (the unrolled ring r > R − 2δ), "top" and "bottom"
//!   the whole top and bottom node layers (docs/MODEL.md §7), all at the scorecard's threshold φ_c;
//! - a run ends perforated, stopped or still moving into the plate ([`End`]): "perforated" and "not
//!   perforated" are read at the end of the run (or at the reading's time), as the paper's pictures show
//!   the end of its runs; the cards say which unperforated balls were stopped and which not yet through;
//! - a case that is missing (its run failed) makes every statement that needs it "not reproduced".

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::field::{Areas, Ring, Symmetry};
use super::outcome::End;

/// Smallest area that counts as damage (mm²).
pub const A_MIN: f64 = 1.0;
/// Smallest D4 Jaccard overlap of a "4-fold symmetric" bottom pattern (a sanity check of the lattice
/// and the measure: an exactly D4-symmetric lattice and load give 1).
pub const SYMMETRY_MIN: f64 = 0.8;
/// Smallest reach ratio (largest / smallest radial reach over 16 sectors) of a "cross-star".
pub const STAR_MIN: f64 = 1.5;
/// Smallest margin between the annulus's and the contact patch's mean φ of a "ring".
pub const RING_MARGIN: f64 = 0.1;

/// The three plates of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Plate {
    /// Epoxy.
    Iso,
    /// Carbon/epoxy (0)6.
    Lam0,
    /// Carbon/epoxy (±45/0)s.
    Lam45,
}

impl Plate {
    /// All three, weakest expected first.
    pub const ALL: [Plate; 3] = [Plate::Iso, Plate::Lam0, Plate::Lam45];

    /// Short name (preset prefix).
    pub fn name(self) -> &'static str {
        match self {
            Plate::Iso => "iso",
            Plate::Lam0 => "lam0",
            Plate::Lam45 => "lam45",
        }
    }

    /// Name as the paper writes it.
    pub fn paper_name(self) -> &'static str {
        match self {
            Plate::Iso => "isotropic",
            Plate::Lam0 => "(0)6",
            Plate::Lam45 => "(±45/0)s",
        }
    }

    /// The plate of a short name.
    pub fn parse(name: &str) -> Option<Plate> {
        Plate::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// Bond model of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Bonds {
    /// The paper's rate-dependent bonds (the default).
    Rate,
    /// PMB (χ = 0).
    Pmb,
}

/// One case: plate, bond model, impact velocity (m/s, integral).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Case {
    /// Which plate of the paper.
    pub plate: Plate,
    /// Rate-dependent or PMB bonds.
    pub bonds: Bonds,
    /// Impact velocity (m/s).
    pub velocity_m_s: u32,
}

impl Case {
    /// A rate-dependent case.
    pub const fn rate(plate: Plate, v: u32) -> Case {
        Case {
            plate,
            bonds: Bonds::Rate,
            velocity_m_s: v,
        }
    }

    /// Short label, e.g. `lam45-60`, `lam45-pmb-100`.
    pub fn label(&self) -> String {
        match self.bonds {
            Bonds::Rate => format!("{}-{}", self.plate.name(), self.velocity_m_s),
            Bonds::Pmb => format!("{}-pmb-{}", self.plate.name(), self.velocity_m_s),
        }
    }

    /// The case of a label written by [`Case::label`].
    pub fn parse(label: &str) -> Option<Case> {
        let (rest, v) = label.rsplit_once('-')?;
        let velocity_m_s = v.parse().ok()?;
        let (plate, bonds) = match rest.strip_suffix("-pmb") {
            Some(p) => (p, Bonds::Pmb),
            None => (rest, Bonds::Rate),
        };
        Some(Case {
            plate: Plate::parse(plate)?,
            bonds,
            velocity_m_s,
        })
    }
}

/// Onset times (s) of damage ≥ [`A_MIN`] in a run's time series (top, bottom, edge slice).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Onset {
    /// First time the edge slice's damaged area reaches `A_MIN` (s); `None` if never.
    pub edge_s: Option<f64>,
    /// The same for the bottom face (s).
    pub bottom_s: Option<f64>,
    /// The same for the top face (s).
    pub top_s: Option<f64>,
}

impl Onset {
    /// First time of each series with an area ≥ [`A_MIN`]; rows are `(t, top, bottom, edge)`.
    pub fn from_series(rows: &[(f64, f64, f64, f64)]) -> Onset {
        let first = |pick: fn(&(f64, f64, f64, f64)) -> f64| {
            rows.iter().find(|r| pick(r) >= A_MIN).map(|r| r.0)
        };
        Onset {
            top_s: first(|r| r.1),
            bottom_s: first(|r| r.2),
            edge_s: first(|r| r.3),
        }
    }
}

/// The energy budget of a run at the time it is read (J; docs/MODEL.md §7).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Energies {
    /// The ball's kinetic energy at impact.
    pub projectile_kinetic_initial: f64,
    /// The ball's kinetic energy.
    pub projectile_kinetic: f64,
    /// The plate's kinetic energy.
    pub plate_kinetic: f64,
    /// Elastic energy of the intact bonds.
    pub strain: f64,
    /// Elastic energy carried away by broken bonds.
    pub broken_bonds: f64,
    /// Dissipated by bond damping.
    pub damping: f64,
    /// Stored in the contact.
    pub contact: f64,
}

/// What the rules need of one run, read at its end (or at the reading's time).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Time the run was read at (s): its end, or the reading's run length.
    pub time_s: f64,
    /// Damaged areas at the scorecard's threshold.
    pub areas: Areas,
    /// The geometric maxima of the same areas (every cell of the region damaged), e.g. the edge slice's
    /// bins × layers × a².
    pub max_areas: Areas,
    /// Perforated, stopped or still moving.
    pub end: End,
    /// Ball velocity along its travel (m/s; negative = rebounding).
    pub residual_m_s: f64,
    /// First sampled time with the ball's centre below the bottom face (s).
    pub perforation_time_s: Option<f64>,
    /// Top-face ring test.
    pub ring: Ring,
    /// Bottom-face symmetry test.
    pub symmetry: Symmetry,
    /// Damage onset times from the time series (at the run's own φ_c).
    pub onset: Onset,
    /// The energy budget.
    pub energy_j: Energies,
}

/// One ballistic-limit probe as the rules see it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitProbe {
    /// Impact velocity (m/s).
    pub velocity_m_s: f64,
    /// Perforated, stopped or still moving at the end of its (possibly extended) run.
    pub end: End,
    /// Ball velocity along its travel at the end (m/s).
    pub residual_m_s: f64,
    /// Its damaged areas at the scorecard's threshold (statement 14's sweep).
    pub areas: Areas,
    /// The run, by its label in the store.
    pub run: String,
}

/// A plate's ballistic-limit search: the bracket of decided outcomes, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Limit {
    /// Highest velocity that stopped the ball (m/s; 0 when every probe perforated).
    pub lo_m_s: f64,
    /// Lowest velocity that perforated (m/s; ∞, written `null`, when none did).
    #[serde(with = "super::json::infinite_as_null")]
    pub hi_m_s: f64,
    /// Why the search did not bracket the limit (range too narrow, or a probe undecided).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The velocity of a probe inside the bracket whose ball was still moving at the end of a run
    /// that could not be made longer (m/s): the bracket decides nothing then.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub undecided_m_s: Option<f64>,
    /// Every probe, by velocity (the table cases of the plate included).
    pub probes: Vec<LimitProbe>,
}

/// Everything the statements are decided on.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Evidence {
    /// Every scored case, by [`Case::label`].
    pub cases: BTreeMap<String, Outcome>,
    /// Velocities of the Fig. 9 series ((±45/0)s, rate-dependent), ascending.
    pub fig9_velocities: Vec<u32>,
    /// Ballistic-limit searches, by [`Plate::name`].
    pub limits: BTreeMap<String, Limit>,
}

impl Evidence {
    /// The outcome of a case.
    pub fn case(&self, case: Case) -> Option<&Outcome> {
        self.cases.get(&case.label())
    }

    /// A plate's limit search.
    pub fn limit(&self, plate: Plate) -> Option<&Limit> {
        self.limits.get(plate.name())
    }
}

/// One decided statement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Statement {
    /// 1–15.
    pub id: u32,
    /// The statement as the paper makes it.
    pub text: String,
    /// Reproduced by the runs.
    pub reproduced: bool,
    /// The rule that decided it.
    pub rule: String,
    /// The measured numbers the rule used (areas mm², velocities m/s, times µs), by name.
    pub numbers: BTreeMap<String, f64>,
    /// Why it could not be decided on full evidence, if so (a missing case).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub missing: Option<String>,
}

/// One statement of the paper: its text, the rule written for it and the code that applies the rule.
struct Rule {
    /// The statement as the paper makes it.
    text: &'static str,
    /// The rule in words (the same text goes into every scorecard).
    rule: &'static str,
    /// Applies the rule: `Some(reproduced)`, or `None` when a case it needs is missing.
    decide: fn(&mut Ctx) -> Option<bool>,
}

/// The fifteen statements, by id − 1.
const STATEMENTS: [Rule; 15] = [
    Rule {
        text: "Table 1 (60 m/s): the isotropic plate is damaged at the edge, the top and the bottom.",
        rule: "iso-60: edge slice ≥ 1 mm², top-centre ≥ 1 mm² and bottom-centre ≥ 1 mm²",
        decide: iso_damaged_everywhere,
    },
    Rule {
        text: "Table 1: its bottom damage is a cross-star with the lattice's 4-fold symmetry.",
        rule: "iso-60: bottom-centre damage (φ ≥ φ_c, r < R − 2δ) ≥ 1 mm² and its largest/smallest radial reach over 16 angular sectors ≥ 1.5 (arms, not a disc). Sanity check, not evidence: its smallest Jaccard overlap with its images under the 7 non-identity symmetries of the square ≥ 0.8 (the lattice and the load are exactly 4-fold symmetric, so this half cannot fail unless the code breaks the symmetry)",
        decide: iso_bottom_cross_star,
    },
    Rule {
        text: "Table 1: (0)6 is damaged at the edge and the bottom only.",
        rule: "lam0-60: edge slice ≥ 1 mm², bottom-centre ≥ 1 mm², top-centre < 1 mm²",
        decide: lam0_edge_and_bottom_only,
    },
    Rule {
        text: "Table 1: (±45/0)s is damaged only at the edge.",
        rule: "lam45-60: edge slice ≥ 1 mm², top-centre < 1 mm², bottom-centre < 1 mm²",
        decide: lam45_edge_only,
    },
    Rule {
        text: "Tables 1–3: no plate is perforated at 60 or 100 m/s.",
        rule: "iso, lam0, lam45 at 60 and 100 m/s: none perforated at the end of the run (stopped or still moving; the card says which)",
        decide: none_perforated_below_200,
    },
    Rule {
        text: "Table 2: every damaged area grows from 60 to 100 m/s.",
        rule: "each plate, each of top, bottom and edge slice that is ≥ 1 mm² at 60 or 100 m/s: area(100) > area(60), or area(100) is the region's geometric maximum (every cell damaged: it cannot grow; the edge slice's is bins × layers × a², 348 mm² on the paper's plates)",
        decide: damage_grows_60_to_100,
    },
    Rule {
        text: "Table 2: bottom-centre damage exceeds top-centre damage (all three plates).",
        rule: "each plate at 100 m/s: bottom-centre > top-centre",
        decide: bottom_centre_above_top_centre,
    },
    Rule {
        text: "Table 2: top damage is a ring around the contact zone.",
        rule: "each plate at 100 m/s, top-face nodes: the contact patch (r < Rp/2) is not itself destroyed (its mean φ < φ_c) and the annulus around it (Rp/2 ≤ r < Rp) is more damaged by a margin (mean φ(annulus) − mean φ(patch) ≥ 0.1)",
        decide: top_ring,
    },
    Rule {
        text: "Table 3: all three plates are perforated at 200 m/s.",
        rule: "iso, lam0, lam45 at 200 m/s: all perforated at the end of the run",
        decide: all_perforated_at_200,
    },
    Rule {
        text: "Table 3: less edge damage at 200 than at 100 m/s.",
        rule: "each plate: edge slice at 200 m/s < edge slice at 100 m/s",
        decide: less_edge_at_200,
    },
    Rule {
        text: "Fig. 9 ((±45/0)s, 30–200 m/s): total damaged area rises to a peak near 170 m/s, then falls.",
        rule: "lam45 (rate) at the Fig. 9 velocities, total T = top + bottom: the velocity of the largest T lies in 160–180 m/s, T there exceeds T at the lowest velocity and T at the highest velocity is lower",
        decide: fig9_peak_near_170,
    },
    Rule {
        text: "Fig. 9: top total above bottom total from 30 to 160 m/s, below from 170 m/s.",
        rule: "lam45 (rate) at the Fig. 9 velocities: top > bottom at every velocity ≤ 160 m/s and top < bottom at every velocity ≥ 170 m/s",
        decide: fig9_top_bottom_cross,
    },
    Rule {
        text: "Table 4: PMB gives more damage than the rate-dependent model at 60, 100 and 140 m/s.",
        rule: "lam45 at 60, 100, 140 m/s: top + bottom of PMB > top + bottom of the rate-dependent model at each",
        decide: pmb_above_rate,
    },
    Rule {
        text: "Abstract: with the impacting velocity increasing gradually, damage occurs first at the edge, then on the bottom surface, finally on the top surface.",
        rule: "each plate, over every rate-dependent run of it in the card (the table cases, the Fig. 9 series and the ballistic-limit probes: a low-velocity sweep): the lowest velocity with edge slice ≥ 1 mm² < the lowest with bottom-centre ≥ 1 mm² < the lowest with top-centre ≥ 1 mm² (a region never damaged counts as later than every velocity run, and two regions never damaged are not ordered)",
        decide: velocity_order_edge_bottom_top,
    },
    Rule {
        text: "Text: strength order (±45/0)s > (0)6 > isotropic (by ballistic limit).",
        rule: "ballistic-limit brackets of decided outcomes [highest stopped, lowest perforated]: lo(lam45) ≥ hi(lam0) and lo(lam0) ≥ hi(iso); a search left undecided by a ball still moving at the end of a run that cannot be made longer decides nothing",
        decide: strength_order,
    },
];

/// The digest of the rule table that names the rules of a scorecard: FNV-1a (64 bit) over every
/// statement's text and rule and the thresholds, as 16 hex digits. A change of a rule's words or of a
/// threshold gives another version; the CI test rescores every committed card with the current rules.
pub fn version() -> String {
    let mut text = format!(
        "A_MIN={A_MIN};SYMMETRY_MIN={SYMMETRY_MIN};STAR_MIN={STAR_MIN};RING_MARGIN={RING_MARGIN}\n"
    );
    for (k, r) in STATEMENTS.iter().enumerate() {
        text.push_str(&format!("{}|{}|{}\n", k + 1, r.text, r.rule));
    }
    format!("{:016x}", fnv1a(text.as_bytes()))
}

/// FNV-1a (64 bit): a digest that is stable across runs, machines and Rust versions (std's hasher is
/// not), for names of runs and of rule versions.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Collects numbers and the missing cases while a rule runs.
struct Ctx<'a> {
    ev: &'a Evidence,
    phi_c: f64,
    numbers: BTreeMap<String, f64>,
    missing: Vec<String>,
}

impl<'a> Ctx<'a> {
    fn get(&mut self, case: Case) -> Option<&'a Outcome> {
        let o = self.ev.case(case);
        if o.is_none() {
            self.missing.push(case.label());
        }
        o
    }

    fn note(&mut self, name: impl Into<String>, v: f64) -> f64 {
        self.numbers.insert(name.into(), v);
        v
    }

    /// A case's area, noted as `LABEL NAME`.
    fn area(&mut self, case: Case, name: &str, pick: fn(&Areas) -> f64) -> Option<f64> {
        let o = self.get(case)?;
        Some(self.note(format!("{} {name}", case.label()), pick(&o.areas)))
    }
}

/// Decides all fifteen statements at the damage threshold `phi_c` the evidence was measured at.
pub fn score(ev: &Evidence, phi_c: f64) -> Vec<Statement> {
    (1..=15).map(|id| decide(ev, phi_c, id)).collect()
}

fn decide(ev: &Evidence, phi_c: f64, id: u32) -> Statement {
    let statement = &STATEMENTS[id as usize - 1];
    let mut c = Ctx {
        ev,
        phi_c,
        numbers: BTreeMap::new(),
        missing: Vec::new(),
    };
    let rep = (statement.decide)(&mut c).unwrap_or(false);
    c.missing.sort();
    c.missing.dedup();
    Statement {
        id,
        text: statement.text.into(),
        reproduced: rep && c.missing.is_empty(),
        rule: statement.rule.into(),
        numbers: c.numbers,
        missing: (!c.missing.is_empty()).then(|| format!("no result for {}", c.missing.join(", "))),
    }
}

/// Every plate's value of `f`, all of them evaluated (so all numbers are noted) before the `all`.
fn each_plate(c: &mut Ctx, mut f: impl FnMut(&mut Ctx, Plate) -> Option<bool>) -> Option<bool> {
    let v: Vec<Option<bool>> = Plate::ALL.iter().map(|&p| f(c, p)).collect();
    v.into_iter().try_fold(true, |acc, x| Some(acc & x?))
}

/// `acc && ok`, or `None` once any part is missing (every part is still evaluated, so its numbers
/// are noted).
fn and(acc: Option<bool>, ok: Option<bool>) -> Option<bool> {
    Some(acc? && ok?)
}

fn top(a: &Areas) -> f64 {
    a.top_mm2
}
fn bottom(a: &Areas) -> f64 {
    a.bottom_mm2
}
fn top_centre(a: &Areas) -> f64 {
    a.top_centre_mm2
}
fn bottom_centre(a: &Areas) -> f64 {
    a.bottom_centre_mm2
}
fn edge(a: &Areas) -> f64 {
    a.edge_mm2
}
fn top_plus_bottom(a: &Areas) -> f64 {
    a.top_mm2 + a.bottom_mm2
}

/// (edge slice, top-centre, bottom-centre) of a case, each noted.
fn edge_top_bottom(c: &mut Ctx, k: Case) -> (Option<f64>, Option<f64>, Option<f64>) {
    (
        c.area(k, "edge", edge),
        c.area(k, "top-centre", top_centre),
        c.area(k, "bottom-centre", bottom_centre),
    )
}

/// Statement 1.
fn iso_damaged_everywhere(c: &mut Ctx) -> Option<bool> {
    let (e, t, b) = edge_top_bottom(c, Case::rate(Plate::Iso, 60));
    Some(e? >= A_MIN && t? >= A_MIN && b? >= A_MIN)
}

/// Statement 2: the star decides, the symmetry is a sanity check that must hold too.
fn iso_bottom_cross_star(c: &mut Ctx) -> Option<bool> {
    let k = Case::rate(Plate::Iso, 60);
    let b = c.area(k, "bottom-centre", bottom_centre)?;
    let s = c.get(k)?.symmetry;
    c.note(
        "iso-60 bottom-centre min D4 Jaccard (sanity check)",
        s.min_jaccard,
    );
    c.note("iso-60 bottom-centre reach ratio", s.reach_ratio);
    Some(b >= A_MIN && s.min_jaccard >= SYMMETRY_MIN && s.reach_ratio >= STAR_MIN)
}

/// Statement 3.
fn lam0_edge_and_bottom_only(c: &mut Ctx) -> Option<bool> {
    let (e, t, b) = edge_top_bottom(c, Case::rate(Plate::Lam0, 60));
    Some(e? >= A_MIN && b? >= A_MIN && t? < A_MIN)
}

/// Statement 4.
fn lam45_edge_only(c: &mut Ctx) -> Option<bool> {
    let (e, t, b) = edge_top_bottom(c, Case::rate(Plate::Lam45, 60));
    Some(e? >= A_MIN && t? < A_MIN && b? < A_MIN)
}

/// Every plate at each of `speeds` perforated (`want`) or not at the end of its run, with the
/// outcomes noted.
fn perforation_at(c: &mut Ctx, speeds: &[u32], want: bool) -> Option<bool> {
    let mut all = Some(true);
    for p in Plate::ALL {
        for &v in speeds {
            let k = Case::rate(p, v);
            let ok = c.get(k).map(|o| (o.end, o.residual_m_s)).map(|(end, vr)| {
                let l = k.label();
                c.note(
                    format!("{l} perforated"),
                    f64::from(u8::from(end == End::Perforated)),
                );
                c.note(
                    format!("{l} still moving"),
                    f64::from(u8::from(end == End::Moving)),
                );
                c.note(format!("{l} residual velocity"), vr);
                (end == End::Perforated) == want
            });
            all = and(all, ok);
        }
    }
    all
}

/// Statement 5.
fn none_perforated_below_200(c: &mut Ctx) -> Option<bool> {
    perforation_at(c, &[60, 100], false)
}

/// Statement 9.
fn all_perforated_at_200(c: &mut Ctx) -> Option<bool> {
    perforation_at(c, &[200], true)
}

/// Statement 6: an area at its geometric maximum at 100 m/s cannot grow and counts as not shrinking.
fn damage_grows_60_to_100(c: &mut Ctx) -> Option<bool> {
    each_plate(c, |c, p| {
        let mut ok = Some(true);
        for (name, pick) in [
            ("top", top as fn(&Areas) -> f64),
            ("bottom", bottom),
            ("edge", edge),
        ] {
            let lo = c.area(Case::rate(p, 60), name, pick);
            let hi = c.area(Case::rate(p, 100), name, pick);
            let max = c.get(Case::rate(p, 100)).map(|o| pick(&o.max_areas));
            if let Some(m) = max {
                c.note(format!("{} {name} maximum", p.name()), m);
            }
            let grows = lo
                .zip(hi)
                .zip(max)
                .map(|((lo, hi), max)| lo.max(hi) < A_MIN || hi > lo || hi >= max);
            ok = and(ok, grows);
        }
        ok
    })
}

/// Statement 7.
fn bottom_centre_above_top_centre(c: &mut Ctx) -> Option<bool> {
    each_plate(c, |c, p| {
        let k = Case::rate(p, 100);
        let (b, t) = (
            c.area(k, "bottom-centre", bottom_centre),
            c.area(k, "top-centre", top_centre),
        );
        Some(b? > t?)
    })
}

/// Statement 8: an intact (on average undamaged) patch inside a more damaged annulus.
fn top_ring(c: &mut Ctx) -> Option<bool> {
    each_plate(c, |c, p| {
        let k = Case::rate(p, 100);
        let r = c.get(k)?.ring;
        c.note(format!("{} top patch mean φ", k.label()), r.patch_mean);
        c.note(format!("{} top annulus mean φ", k.label()), r.annulus_mean);
        Some(r.patch_mean < c.phi_c && r.annulus_mean - r.patch_mean >= RING_MARGIN)
    })
}

/// Statement 10.
fn less_edge_at_200(c: &mut Ctx) -> Option<bool> {
    each_plate(c, |c, p| {
        let (hi, lo) = (
            c.area(Case::rate(p, 200), "edge", edge),
            c.area(Case::rate(p, 100), "edge", edge),
        );
        Some(hi? < lo?)
    })
}

/// The Fig. 9 series `(velocity, top, bottom)` of (±45/0)s, every area noted; `None` unless every
/// velocity has a result.
fn fig9_series(c: &mut Ctx) -> Option<Vec<(u32, f64, f64)>> {
    let vs = c.ev.fig9_velocities.clone();
    let mut series = Vec::new();
    for &v in &vs {
        let k = Case::rate(Plate::Lam45, v);
        let (t, b) = (c.area(k, "top", top), c.area(k, "bottom", bottom));
        if let (Some(t), Some(b)) = (t, b) {
            series.push((v, t, b));
        }
    }
    (series.len() == vs.len() && !series.is_empty()).then_some(series)
}

/// Statement 11.
fn fig9_peak_near_170(c: &mut Ctx) -> Option<bool> {
    let series = fig9_series(c)?;
    let (mut best, mut vbest) = (f64::NEG_INFINITY, 0);
    for &(v, t, b) in &series {
        if t + b > best {
            (best, vbest) = (t + b, v);
        }
    }
    c.note("peak velocity", f64::from(vbest));
    c.note("peak total", best);
    let total = |i: usize| series[i].1 + series[i].2;
    let (first, last) = (total(0), total(series.len() - 1));
    Some((160..=180).contains(&vbest) && best > first && last < best)
}

/// Statement 12.
fn fig9_top_bottom_cross(c: &mut Ctx) -> Option<bool> {
    let series = fig9_series(c)?;
    Some(series.iter().all(|&(v, t, b)| match v {
        ..=160 => t > b,
        170.. => t < b,
        _ => true,
    }))
}

/// Statement 13.
fn pmb_above_rate(c: &mut Ctx) -> Option<bool> {
    let mut ok = Some(true);
    for v in [60, 100, 140] {
        let rate = Case::rate(Plate::Lam45, v);
        let pmb = Case {
            bonds: Bonds::Pmb,
            ..rate
        };
        let r = c.area(rate, "top+bottom", top_plus_bottom);
        let p = c.area(pmb, "top+bottom", top_plus_bottom);
        ok = and(ok, r.zip(p).map(|(r, p)| p > r));
    }
    ok
}

/// A plate's low-velocity sweep: `(velocity, areas)` of every rate-dependent run of it in the
/// evidence (cases and limit probes), by velocity, one per velocity.
fn sweep(ev: &Evidence, plate: Plate) -> Vec<(f64, Areas)> {
    let mut runs: Vec<(f64, Areas)> = ev
        .cases
        .iter()
        .filter_map(|(label, o)| {
            let k = Case::parse(label)?;
            (k.plate == plate && k.bonds == Bonds::Rate)
                .then(|| (f64::from(k.velocity_m_s), o.areas))
        })
        .collect();
    if let Some(l) = ev.limit(plate) {
        runs.extend(l.probes.iter().map(|p| (p.velocity_m_s, p.areas)));
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    runs.dedup_by(|a, b| a.0 == b.0);
    runs
}

/// Statement 14: the order in impact velocity in which the regions are first damaged.
fn velocity_order_edge_bottom_top(c: &mut Ctx) -> Option<bool> {
    each_plate(c, |c, p| {
        let runs = sweep(c.ev, p);
        if runs.is_empty() {
            c.missing.push(format!("{} runs", p.name()));
            return None;
        }
        let first = |pick: fn(&Areas) -> f64| {
            runs.iter()
                .find(|(_, a)| pick(a) >= A_MIN)
                .map_or(f64::INFINITY, |r| r.0)
        };
        let (e, b, t) = (first(edge), first(bottom_centre), first(top_centre));
        c.note(format!("{} lowest velocity run", p.name()), runs[0].0);
        c.note(format!("{} runs in the sweep", p.name()), runs.len() as f64);
        for (name, v) in [("edge", e), ("bottom-centre", b), ("top-centre", t)] {
            c.note(format!("{} first {name} damage (m/s)", p.name()), v);
        }
        Some(e.is_finite() && e < b && b < t)
    })
}

/// Statement 15.
fn strength_order(c: &mut Ctx) -> Option<bool> {
    let mut get = |p: Plate| {
        let l = c.ev.limit(p).cloned();
        match l {
            Some(l) => {
                c.note(format!("{} limit bracket lo", p.name()), l.lo_m_s);
                c.note(format!("{} limit bracket hi", p.name()), l.hi_m_s);
                if let Some(v) = l.undecided_m_s {
                    c.note(format!("{} undecided at (m/s)", p.name()), v);
                    return Some(None);
                }
                Some(Some(l))
            }
            None => {
                c.missing.push(format!("{} ballistic limit", p.name()));
                None
            }
        }
    };
    let (i, l0, l45) = (get(Plate::Iso), get(Plate::Lam0), get(Plate::Lam45));
    let (Some(i), Some(l0), Some(l45)) = (i?, l0?, l45?) else {
        return Some(false);
    };
    Some(l45.lo_m_s >= l0.hi_m_s && l0.lo_m_s >= i.hi_m_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn areas(top_c: f64, bottom_c: f64, edge: f64) -> Areas {
        Areas {
            threshold: 0.3,
            top_mm2: top_c,
            top_centre_mm2: top_c,
            bottom_mm2: bottom_c,
            bottom_centre_mm2: bottom_c,
            edge_mm2: edge,
        }
    }

    fn outcome(top_c: f64, bottom_c: f64, edge: f64, perforated: bool) -> Outcome {
        Outcome {
            time_s: 3e-4,
            areas: areas(top_c, bottom_c, edge),
            max_areas: areas(1000.0, 1000.0, 348.0),
            end: if perforated {
                End::Perforated
            } else {
                End::Stopped
            },
            residual_m_s: if perforated { 30.0 } else { -1.0 },
            perforation_time_s: perforated.then_some(1e-4),
            ring: Ring {
                patch_mean: 0.1,
                annulus_mean: 0.4,
            },
            symmetry: Symmetry {
                nodes: 40,
                min_jaccard: 0.95,
                reach_ratio: 2.0,
            },
            onset: Onset {
                edge_s: Some(10e-6),
                bottom_s: Some(20e-6),
                top_s: Some(30e-6),
            },
            energy_j: Energies::default(),
        }
    }

    fn probe(v: f64, end: End, a: Areas) -> LimitProbe {
        LimitProbe {
            velocity_m_s: v,
            end,
            residual_m_s: 0.0,
            areas: a,
            run: format!("v{v}"),
        }
    }

    fn limit(lo: f64, hi: f64, probes: Vec<LimitProbe>) -> Limit {
        Limit {
            lo_m_s: lo,
            hi_m_s: hi,
            error: None,
            undecided_m_s: None,
            probes,
        }
    }

    fn get(ev: &mut Evidence, k: Case) -> &mut Outcome {
        ev.cases.get_mut(&k.label()).expect("case")
    }

    /// Synthetic evidence shaped like the paper's statements, every one true.
    fn paper_like() -> Evidence {
        use Plate::*;
        let mut ev = Evidence::default();
        let mut put = |k: Case, o: Outcome| ev.cases.insert(k.label(), o);
        put(Case::rate(Iso, 60), outcome(10.0, 20.0, 30.0, false));
        put(Case::rate(Iso, 100), outcome(15.0, 30.0, 40.0, false));
        put(Case::rate(Iso, 200), outcome(50.0, 60.0, 20.0, true));
        put(Case::rate(Lam0, 60), outcome(0.0, 20.0, 10.0, false));
        put(Case::rate(Lam0, 100), outcome(0.0, 30.0, 12.0, false));
        put(Case::rate(Lam0, 200), outcome(20.0, 60.0, 5.0, true));
        put(Case::rate(Lam45, 60), outcome(0.0, 0.5, 10.0, false));
        put(Case::rate(Lam45, 100), outcome(2.0, 10.0, 12.0, false));
        put(Case::rate(Lam45, 200), outcome(40.0, 90.0, 5.0, true));
        // Fig. 9: top > bottom up to 160, then below; total peaks at 170.
        for (v, t, b) in [(30, 3.0, 1.0), (130, 50.0, 40.0), (170, 60.0, 80.0)] {
            put(Case::rate(Lam45, v), outcome(t, b, 5.0, false));
        }
        put(Case::rate(Lam45, 140), outcome(10.0, 10.0, 1.0, false));
        for v in [60, 100, 140] {
            put(
                Case {
                    plate: Lam45,
                    bonds: Bonds::Pmb,
                    velocity_m_s: v,
                },
                outcome(100.0, 100.0, 1.0, false),
            );
        }
        // Overwrite the table cases' top/bottom to fit Fig. 9 too.
        for (v, t, b) in [(60, 5.0, 0.5), (100, 20.0, 10.0), (200, 40.0, 90.0)] {
            let o = get(&mut ev, Case::rate(Lam45, v));
            o.areas.top_mm2 = t;
            o.areas.bottom_mm2 = b;
        }
        // Low-velocity probes: edge first, then bottom, then top (iso at 20, 30, 40 m/s).
        let iso_probes = vec![
            probe(20.0, End::Stopped, areas(0.0, 0.0, 5.0)),
            probe(30.0, End::Stopped, areas(0.0, 2.0, 8.0)),
            probe(40.0, End::Stopped, areas(2.0, 3.0, 9.0)),
        ];
        // (0)6 and (±45/0)s: their table cases order them already (lam0: top only at 200 m/s).
        ev.limits
            .insert("iso".into(), limit(120.0, 130.0, iso_probes));
        ev.limits.insert(
            "lam0".into(),
            limit(
                140.0,
                150.0,
                vec![probe(20.0, End::Stopped, areas(0.0, 0.0, 2.0))],
            ),
        );
        ev.limits.insert(
            "lam45".into(),
            limit(
                160.0,
                170.0,
                vec![probe(20.0, End::Stopped, areas(0.0, 0.0, 2.0))],
            ),
        );
        // (±45/0)s: no centre damage at 30 m/s, bottom-centre from 100 m/s, top-centre from 140 m/s.
        let a = &mut get(&mut ev, Case::rate(Lam45, 30)).areas;
        (a.top_centre_mm2, a.bottom_centre_mm2) = (0.0, 0.0);
        get(&mut ev, Case::rate(Lam45, 100)).areas.top_centre_mm2 = 0.5;
        get(&mut ev, Case::rate(Lam45, 130)).areas.top_centre_mm2 = 0.5;
        ev.fig9_velocities = vec![30, 60, 100, 130, 170, 200];
        ev
    }

    #[test]
    fn paper_like_evidence_reproduces_every_statement() {
        let s = score(&paper_like(), 0.3);
        assert_eq!(s.len(), 15);
        for st in &s {
            assert!(st.reproduced, "{}: {:?}", st.id, st);
            assert!(st.missing.is_none());
        }
    }

    #[test]
    fn each_rule_can_fail() {
        use Plate::*;
        type Spoil = fn(&mut Evidence);
        let cases: [(u32, Spoil); 15] = [
            (1, |e| get(e, Case::rate(Iso, 60)).areas.edge_mm2 = 0.5),
            (2, |e| {
                get(e, Case::rate(Iso, 60)).symmetry.reach_ratio = 1.1
            }),
            (3, |e| get(e, Case::rate(Lam0, 60)).areas.edge_mm2 = 0.5),
            (4, |e| {
                get(e, Case::rate(Lam45, 60)).areas.bottom_centre_mm2 = 1.0
            }),
            (5, |e| get(e, Case::rate(Lam45, 100)).end = End::Perforated),
            (6, |e| get(e, Case::rate(Iso, 100)).areas.edge_mm2 = 30.0),
            (7, |e| {
                get(e, Case::rate(Lam0, 100)).areas.top_centre_mm2 = 31.0
            }),
            (8, |e| get(e, Case::rate(Lam0, 100)).ring.patch_mean = 0.9),
            (9, |e| get(e, Case::rate(Iso, 200)).end = End::Moving),
            (10, |e| get(e, Case::rate(Lam45, 200)).areas.edge_mm2 = 12.0),
            (11, |e| get(e, Case::rate(Lam45, 130)).areas.top_mm2 = 500.0),
            (12, |e| get(e, Case::rate(Lam45, 30)).areas.bottom_mm2 = 4.0),
            (13, |e| {
                let a = &mut get(
                    e,
                    Case {
                        plate: Lam45,
                        bonds: Bonds::Pmb,
                        velocity_m_s: 140,
                    },
                )
                .areas;
                a.top_mm2 = 1.0;
                a.bottom_mm2 = 1.0;
            }),
            (14, |e| {
                e.limits.get_mut("iso").expect("iso").probes[1]
                    .areas
                    .top_centre_mm2 = 2.0
            }),
            (15, |e| {
                e.limits.get_mut("lam0").expect("lam0").hi_m_s = 165.0
            }),
        ];
        for (id, spoil) in cases {
            let mut ev = paper_like();
            spoil(&mut ev);
            let s = score(&ev, 0.3);
            for st in &s {
                assert_eq!(
                    st.reproduced,
                    st.id != id,
                    "spoiling {id} changed {}: {st:?}",
                    st.id
                );
            }
        }
    }

    #[test]
    fn the_reviewed_rules_say_what_the_paper_says() {
        use Plate::*;
        // 6: an edge slice saturated at its maximum at 60 and 100 m/s does not count as shrinking.
        let mut ev = paper_like();
        get(&mut ev, Case::rate(Iso, 60)).areas.edge_mm2 = 348.0;
        get(&mut ev, Case::rate(Iso, 100)).areas.edge_mm2 = 348.0;
        assert!(score(&ev, 0.3)[5].reproduced);
        get(&mut ev, Case::rate(Iso, 100)).areas.edge_mm2 = 347.75;
        assert!(!score(&ev, 0.3)[5].reproduced);
        // 8: a destroyed patch in a destroyed annulus (a hole, 0.97 vs 0.99) is not a ring; nor is a
        // patch that is less damaged by less than the margin.
        let mut ev = paper_like();
        let r = &mut get(&mut ev, Case::rate(Lam45, 100)).ring;
        (r.patch_mean, r.annulus_mean) = (0.97, 0.99);
        assert!(!score(&ev, 0.3)[7].reproduced);
        let r = &mut get(&mut ev, Case::rate(Lam45, 100)).ring;
        (r.patch_mean, r.annulus_mean) = (0.2, 0.25);
        assert!(!score(&ev, 0.3)[7].reproduced);
        // 5: a ball still moving at the end of the run is not perforated (the card says so).
        let mut ev = paper_like();
        get(&mut ev, Case::rate(Lam0, 100)).end = End::Moving;
        let st = &score(&ev, 0.3)[4];
        assert!(st.reproduced);
        assert_eq!(st.numbers["lam0-100 still moving"], 1.0);
        // 14: the time order inside iso-60 no longer decides it.
        let mut ev = paper_like();
        get(&mut ev, Case::rate(Iso, 60)).onset.top_s = Some(1e-6);
        assert!(score(&ev, 0.3)[13].reproduced);
        // 15: an undecided limit decides nothing.
        let mut ev = paper_like();
        ev.limits.get_mut("iso").expect("iso").undecided_m_s = Some(60.0);
        assert!(!score(&ev, 0.3)[14].reproduced);
    }

    #[test]
    fn a_missing_case_is_named_and_not_reproduced() {
        let mut ev = paper_like();
        ev.cases.remove(&Case::rate(Plate::Lam0, 100).label());
        let s = score(&ev, 0.3);
        for id in [5, 6, 7, 8, 10] {
            let st = &s[id - 1];
            assert!(!st.reproduced);
            assert_eq!(
                st.missing.as_deref(),
                Some("no result for lam0-100"),
                "{id}"
            );
        }
        assert!(s[0].reproduced);
    }

    #[test]
    fn labels_parse_back_and_the_version_is_stable() {
        for k in [
            Case::rate(Plate::Iso, 60),
            Case {
                plate: Plate::Lam45,
                bonds: Bonds::Pmb,
                velocity_m_s: 140,
            },
        ] {
            assert_eq!(Case::parse(&k.label()), Some(k));
        }
        assert_eq!(Case::parse("lam3-60"), None);
        assert_eq!(version(), version());
        assert_eq!(version().len(), 16);
        // FNV-1a of "a" (the published test vector).
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn evidence_round_trips_through_json() {
        let mut ev = paper_like();
        ev.limits.get_mut("iso").expect("iso").hi_m_s = f64::INFINITY;
        let text = serde_json::to_string(&ev).expect("json");
        let back: Evidence = serde_json::from_str(&text).expect("parse");
        assert_eq!(back, ev);
    }

    #[test]
    fn onsets_come_from_the_first_sample_over_one_square_millimetre() {
        let rows = [
            (0.0, 0.0, 0.0, 0.0),
            (1e-6, 0.25, 0.0, 1.0),
            (2e-6, 0.5, 1.5, 2.0),
            (3e-6, 1.0, 2.0, 2.0),
        ];
        let o = Onset::from_series(&rows);
        assert_eq!(
            (o.edge_s, o.bottom_s, o.top_s),
            (Some(1e-6), Some(2e-6), Some(3e-6))
        );
        assert_eq!(Onset::from_series(&rows[..2]).top_s, None);
    }
}
