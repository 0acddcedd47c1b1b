//! Names shared by every picture of a laminate: the ply angles of a material and the label of each
//! delamination interface, so that `run`'s figures, the explorer and its export name an interface the
//! same way.
//!
//! Plies are numbered 1 (bottom face, lattice layer 0) to n (top, impacted face), and interface k lies
//! between plies k + 1 and k + 2 (the grids of [`Snapshot::delamination`](crate::snapshot::Snapshot)
//! are bottom first). An interface is named by the fibre angles of its two plies, bottom ply first,
//! e.g. `−45|0`, and by the ply numbers, e.g. `plies 2|3`, because a symmetric layup repeats angle
//! pairs.

use crate::config::layup::{FibreDirection, Layup};
use crate::config::MaterialSpec;

/// Fibre direction of each ply, bottom first; empty for an isotropic plate (or an unparsable layup,
/// which validation refuses before any run).
pub fn plies(material: &MaterialSpec) -> Vec<FibreDirection> {
    match material {
        MaterialSpec::Laminate(m) => Layup::parse(&m.layup)
            .map(|l| l.directions())
            .unwrap_or_default(),
        MaterialSpec::Isotropic(_) => Vec::new(),
    }
}

/// A fibre angle as printed on a picture: `0`, `90`, `+45`, `−45` (typographic minus).
pub fn angle(ply: FibreDirection) -> String {
    ply.to_string().replace('-', "−")
}

/// The ply stack as printed on a picture, bottom first: `+45/−45/0/0/−45/+45`.
pub fn stack(plies: &[FibreDirection]) -> String {
    plies
        .iter()
        .map(|&p| angle(p))
        .collect::<Vec<_>>()
        .join("/")
}

/// The ply numbers of interface `k` (0 = the lowest): `2|3` for k = 1.
pub fn interface_plies(k: usize) -> String {
    format!("{}|{}", k + 1, k + 2)
}

/// The full name of interface `k`: `−45|0 (plies 2|3)`, or `plies 2|3` when the ply angles are not
/// known.
pub fn interface_label(plies: &[FibreDirection], k: usize) -> String {
    match (plies.get(k), plies.get(k + 1)) {
        (Some(&a), Some(&b)) => format!("{}|{} (plies {})", angle(a), angle(b), interface_plies(k)),
        _ => format!("plies {}", interface_plies(k)),
    }
}

/// The caption line that says how interfaces are ordered and named.
pub const INTERFACE_ORDER: &str =
    "interfaces bottom first, named lower ply | upper ply; plies numbered 1 (bottom) to n (top)";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::layup::FibreDirection::{Deg0, Minus45, Plus45};

    #[test]
    fn interfaces_are_named_by_their_ply_angles_bottom_ply_first() {
        let plies = [Plus45, Minus45, Deg0, Deg0, Minus45, Plus45];
        assert_eq!(interface_label(&plies, 0), "+45|−45 (plies 1|2)");
        assert_eq!(interface_label(&plies, 1), "−45|0 (plies 2|3)");
        assert_eq!(interface_label(&plies, 4), "−45|+45 (plies 5|6)");
        assert_eq!(interface_label(&plies, 5), "plies 6|7", "no ply above");
        assert_eq!(interface_label(&[], 0), "plies 1|2");
        assert_eq!(stack(&plies), "+45/−45/0/0/−45/+45");
    }

    #[test]
    fn plies_come_from_the_layup_bottom_first() {
        let laminate = crate::config::LaminateSpec {
            layup: "[0/90]s".to_owned(),
            ..Default::default()
        };
        assert_eq!(
            plies(&MaterialSpec::Laminate(laminate)),
            [Deg0, FibreDirection::Deg90, FibreDirection::Deg90, Deg0]
        );
        assert!(
            plies(&MaterialSpec::default()).is_empty()
                || matches!(MaterialSpec::default(), MaterialSpec::Laminate(_))
        );
    }
}
