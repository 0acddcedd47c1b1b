//! The fifteen statements of the paper (Sun & Huang 2016; docs/MODEL.md §9 and issue 8) and the rule that
//! decides each one from measured numbers. The rules are the same for every hypothesis: a hypothesis
//! changes the runs, never the rules. docs/PAPER-STUDY.md gives the same rules in prose.
//!
//! Conventions of every rule:
//! - "damaged" means an area of at least [`A_MIN`] = 1 mm² (four lattice cells at a = 0.5 mm), "not
//!   damaged" less than that;
//! - "centre" is r < R − 2δ, "edge" the edge slice (the unrolled ring r > R − 2δ), "top" and "bottom"
//!   the whole top and bottom node layers (docs/MODEL.md §7), all at the scorecard's threshold φ_c;
//! - a case that is missing (its run failed) makes every statement that needs it "not reproduced".

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::field::{Areas, Ring, Symmetry};

/// Smallest area that counts as damage (mm²).
pub const A_MIN: f64 = 1.0;
/// Smallest D4 Jaccard overlap of a "4-fold symmetric" bottom pattern.
pub const SYMMETRY_MIN: f64 = 0.8;
/// Smallest reach ratio (largest / smallest radial reach over 16 sectors) of a "cross-star".
pub const STAR_MIN: f64 = 1.5;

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

/// What the rules need of one finished run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Final damaged areas at the scorecard's threshold.
    pub areas: Areas,
    /// The ball's centre passed below the bottom face.
    pub perforated: bool,
    /// Final ball velocity along its travel (m/s).
    pub residual_m_s: f64,
    /// Top-face ring test.
    pub ring: Ring,
    /// Bottom-face symmetry test.
    pub symmetry: Symmetry,
    /// Damage onset times from the time series.
    pub onset: Onset,
}

/// The bracket of a plate's ballistic limit: the highest velocity that did not perforate (0 when
/// every probe perforated) and the lowest that did (∞ when none did).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limit {
    /// Highest velocity that did not perforate (m/s; 0 when every probe perforated).
    pub lo_m_s: f64,
    /// Lowest velocity that perforated (m/s; ∞ when none did).
    pub hi_m_s: f64,
}

/// Everything the statements are decided on.
#[derive(Debug, Clone, Default)]
pub struct Evidence {
    /// Every scored case.
    pub cases: BTreeMap<Case, Outcome>,
    /// Velocities of the Fig. 9 series ((±45/0)s, rate-dependent), ascending.
    pub fig9_velocities: Vec<u32>,
    /// Ballistic-limit brackets.
    pub limits: BTreeMap<Plate, Limit>,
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
        rule: "iso-60: bottom-centre damage (φ ≥ φ_c, r < R − 2δ) ≥ 1 mm², its smallest Jaccard overlap with its images under the 7 non-identity symmetries of the square ≥ 0.8, and its largest/smallest radial reach over 16 angular sectors ≥ 1.5 (arms, not a disc)",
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
        rule: "iso, lam0, lam45 at 60 and 100 m/s: none perforated (ball centre never below the bottom face)",
        decide: none_perforated_below_200,
    },
    Rule {
        text: "Table 2: every damaged area grows from 60 to 100 m/s.",
        rule: "each plate, each of top, bottom and edge slice that is ≥ 1 mm² at 60 or 100 m/s: area(100) > area(60)",
        decide: damage_grows_60_to_100,
    },
    Rule {
        text: "Table 2: bottom-centre damage exceeds top-centre damage (all three plates).",
        rule: "each plate at 100 m/s: bottom-centre > top-centre",
        decide: bottom_centre_above_top_centre,
    },
    Rule {
        text: "Table 2: top damage is a ring around the contact zone.",
        rule: "each plate at 100 m/s: mean φ of top-face nodes with r < Rp/2 (the contact patch) < mean φ of top-face nodes with Rp/2 ≤ r < Rp (the annulus around it)",
        decide: top_ring,
    },
    Rule {
        text: "Table 3: all three plates are perforated at 200 m/s.",
        rule: "iso, lam0, lam45 at 200 m/s: all perforated",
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
        text: "Text: in the isotropic plate at 60 m/s damage appears first at the edge, then the bottom, then the top (onset times from the time series).",
        rule: "iso-60 time series at the run's own φ_c (onset = first sample with area ≥ 1 mm²): t(edge slice) < t(bottom) < t(top), all three present",
        decide: onset_edge_bottom_top,
    },
    Rule {
        text: "Text: strength order (±45/0)s > (0)6 > isotropic (by ballistic limit).",
        rule: "ballistic-limit brackets [highest not perforating, lowest perforating]: lo(lam45) ≥ hi(lam0) and lo(lam0) ≥ hi(iso)",
        decide: strength_order,
    },
];

/// Collects numbers and the missing cases while a rule runs.
struct Ctx<'a> {
    ev: &'a Evidence,
    numbers: BTreeMap<String, f64>,
    missing: Vec<String>,
}

impl<'a> Ctx<'a> {
    fn get(&mut self, case: Case) -> Option<&'a Outcome> {
        let o = self.ev.cases.get(&case);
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

/// Decides all fifteen statements.
pub fn score(ev: &Evidence) -> Vec<Statement> {
    (1..=15).map(|id| decide(ev, id)).collect()
}

fn decide(ev: &Evidence, id: u32) -> Statement {
    let statement = &STATEMENTS[id as usize - 1];
    let mut c = Ctx {
        ev,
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

/// Statement 2.
fn iso_bottom_cross_star(c: &mut Ctx) -> Option<bool> {
    let k = Case::rate(Plate::Iso, 60);
    let b = c.area(k, "bottom-centre", bottom_centre)?;
    let s = c.get(k)?.symmetry;
    c.note("iso-60 bottom-centre min D4 Jaccard", s.min_jaccard);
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

/// Every plate at each of `speeds` perforated (`want`) or not, with the numbers noted.
fn perforation_at(c: &mut Ctx, speeds: &[u32], want: bool) -> Option<bool> {
    let mut all = Some(true);
    for p in Plate::ALL {
        for &v in speeds {
            let k = Case::rate(p, v);
            let ok = c
                .get(k)
                .map(|o| (o.perforated, o.residual_m_s))
                .map(|(perf, vr)| {
                    c.note(
                        format!("{} perforated", k.label()),
                        f64::from(u8::from(perf)),
                    );
                    c.note(format!("{} residual velocity", k.label()), vr);
                    perf == want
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

/// Statement 6.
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
            let grows = lo.zip(hi).map(|(lo, hi)| lo.max(hi) < A_MIN || hi > lo);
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

/// Statement 8.
fn top_ring(c: &mut Ctx) -> Option<bool> {
    each_plate(c, |c, p| {
        let k = Case::rate(p, 100);
        let r = c.get(k)?.ring;
        c.note(format!("{} top patch mean φ", k.label()), r.patch_mean);
        c.note(format!("{} top annulus mean φ", k.label()), r.annulus_mean);
        Some(r.patch_mean < r.annulus_mean)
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

/// Statement 14.
fn onset_edge_bottom_top(c: &mut Ctx) -> Option<bool> {
    let o = c.get(Case::rate(Plate::Iso, 60))?.onset;
    let us = |t: Option<f64>| t.map_or(f64::NAN, |t| t * 1e6);
    c.note("iso-60 onset edge (µs)", us(o.edge_s));
    c.note("iso-60 onset bottom (µs)", us(o.bottom_s));
    c.note("iso-60 onset top (µs)", us(o.top_s));
    match (o.edge_s, o.bottom_s, o.top_s) {
        (Some(e), Some(b), Some(t)) => Some(e < b && b < t),
        _ => Some(false),
    }
}

/// Statement 15.
fn strength_order(c: &mut Ctx) -> Option<bool> {
    let mut get = |p: Plate| {
        let l = c.ev.limits.get(&p).copied();
        match l {
            Some(l) => {
                c.note(format!("{} limit bracket lo", p.name()), l.lo_m_s);
                c.note(format!("{} limit bracket hi", p.name()), l.hi_m_s);
                Some(l)
            }
            None => {
                c.missing.push(format!("{} ballistic limit", p.name()));
                None
            }
        }
    };
    let (i, l0, l45) = (get(Plate::Iso), get(Plate::Lam0), get(Plate::Lam45));
    Some(l45?.lo_m_s >= l0?.hi_m_s && l0?.lo_m_s >= i?.hi_m_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(top_c: f64, bottom_c: f64, edge: f64, perforated: bool) -> Outcome {
        Outcome {
            areas: Areas {
                threshold: 0.3,
                top_mm2: top_c,
                top_centre_mm2: top_c,
                bottom_mm2: bottom_c,
                bottom_centre_mm2: bottom_c,
                edge_mm2: edge,
            },
            perforated,
            residual_m_s: if perforated { 30.0 } else { 0.0 },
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
        }
    }

    /// Synthetic evidence shaped like the paper's statements, every one true.
    fn paper_like() -> Evidence {
        use Plate::*;
        let mut ev = Evidence::default();
        let c = &mut ev.cases;
        c.insert(Case::rate(Iso, 60), outcome(10.0, 20.0, 30.0, false));
        c.insert(Case::rate(Iso, 100), outcome(15.0, 30.0, 40.0, false));
        c.insert(Case::rate(Iso, 200), outcome(50.0, 60.0, 20.0, true));
        c.insert(Case::rate(Lam0, 60), outcome(0.0, 20.0, 10.0, false));
        c.insert(Case::rate(Lam0, 100), outcome(0.0, 30.0, 12.0, false));
        c.insert(Case::rate(Lam0, 200), outcome(20.0, 60.0, 5.0, true));
        c.insert(Case::rate(Lam45, 60), outcome(0.0, 0.5, 10.0, false));
        c.insert(Case::rate(Lam45, 100), outcome(2.0, 10.0, 12.0, false));
        c.insert(Case::rate(Lam45, 200), outcome(40.0, 90.0, 5.0, true));
        // Fig. 9: top > bottom up to 160, then below; total peaks at 170.
        for (v, t, b) in [(30, 3.0, 1.0), (130, 50.0, 40.0), (170, 60.0, 80.0)] {
            c.insert(Case::rate(Lam45, v), outcome(t, b, 5.0, false));
        }
        // Overwrite the table cases' top/bottom to fit Fig. 9 too.
        for (v, t, b) in [(60, 5.0, 0.5), (100, 20.0, 10.0), (200, 40.0, 90.0)] {
            let o = c.get_mut(&Case::rate(Lam45, v)).expect("case");
            o.areas.top_mm2 = t;
            o.areas.bottom_mm2 = b;
        }
        c.insert(Case::rate(Lam45, 140), outcome(10.0, 10.0, 1.0, false));
        for v in [60, 100, 140] {
            c.insert(
                Case {
                    plate: Lam45,
                    bonds: Bonds::Pmb,
                    velocity_m_s: v,
                },
                outcome(100.0, 100.0, 1.0, false),
            );
        }
        ev.fig9_velocities = vec![30, 60, 100, 130, 170, 200];
        ev.limits.insert(
            Iso,
            Limit {
                lo_m_s: 120.0,
                hi_m_s: 130.0,
            },
        );
        ev.limits.insert(
            Lam0,
            Limit {
                lo_m_s: 140.0,
                hi_m_s: 150.0,
            },
        );
        ev.limits.insert(
            Lam45,
            Limit {
                lo_m_s: 160.0,
                hi_m_s: 170.0,
            },
        );
        ev
    }

    #[test]
    fn paper_like_evidence_reproduces_every_statement() {
        let s = score(&paper_like());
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
            (1, |e| {
                e.cases
                    .get_mut(&Case::rate(Iso, 60))
                    .unwrap()
                    .areas
                    .edge_mm2 = 0.5
            }),
            (2, |e| {
                e.cases
                    .get_mut(&Case::rate(Iso, 60))
                    .unwrap()
                    .symmetry
                    .reach_ratio = 1.1
            }),
            (3, |e| {
                e.cases
                    .get_mut(&Case::rate(Lam0, 60))
                    .unwrap()
                    .areas
                    .top_centre_mm2 = 3.0
            }),
            (4, |e| {
                e.cases
                    .get_mut(&Case::rate(Lam45, 60))
                    .unwrap()
                    .areas
                    .bottom_centre_mm2 = 1.0
            }),
            (5, |e| {
                e.cases.get_mut(&Case::rate(Lam45, 100)).unwrap().perforated = true
            }),
            (6, |e| {
                e.cases
                    .get_mut(&Case::rate(Iso, 100))
                    .unwrap()
                    .areas
                    .edge_mm2 = 30.0
            }),
            (7, |e| {
                e.cases
                    .get_mut(&Case::rate(Lam0, 100))
                    .unwrap()
                    .areas
                    .top_centre_mm2 = 31.0
            }),
            (8, |e| {
                e.cases
                    .get_mut(&Case::rate(Lam0, 100))
                    .unwrap()
                    .ring
                    .patch_mean = 0.9
            }),
            (9, |e| {
                e.cases.get_mut(&Case::rate(Iso, 200)).unwrap().perforated = false
            }),
            (10, |e| {
                e.cases
                    .get_mut(&Case::rate(Lam45, 200))
                    .unwrap()
                    .areas
                    .edge_mm2 = 12.0
            }),
            (11, |e| {
                e.cases
                    .get_mut(&Case::rate(Lam45, 130))
                    .unwrap()
                    .areas
                    .top_mm2 = 500.0
            }),
            (12, |e| {
                e.cases
                    .get_mut(&Case::rate(Lam45, 30))
                    .unwrap()
                    .areas
                    .bottom_mm2 = 4.0
            }),
            (13, |e| {
                let a = &mut e
                    .cases
                    .get_mut(&Case {
                        plate: Lam45,
                        bonds: Bonds::Pmb,
                        velocity_m_s: 140,
                    })
                    .unwrap()
                    .areas;
                a.top_mm2 = 1.0;
                a.bottom_mm2 = 1.0;
            }),
            (14, |e| {
                e.cases.get_mut(&Case::rate(Iso, 60)).unwrap().onset.top_s = Some(5e-6)
            }),
            (15, |e| e.limits.get_mut(&Lam0).unwrap().hi_m_s = 165.0),
        ];
        for (id, spoil) in cases {
            let mut ev = paper_like();
            spoil(&mut ev);
            let s = score(&ev);
            for st in &s {
                assert_eq!(
                    st.reproduced,
                    st.id != id,
                    "spoiling {id} changed {}",
                    st.id
                );
            }
        }
    }

    #[test]
    fn a_missing_case_is_named_and_not_reproduced() {
        let mut ev = paper_like();
        ev.cases.remove(&Case::rate(Plate::Lam0, 100));
        let s = score(&ev);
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
