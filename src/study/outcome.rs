//! How a run left the ball (issue 20, item 6): perforated, stopped, or still moving into the plate when
//! the run ended. A run that ends with the ball still moving down has decided nothing about perforation:
//! a longer run might stop the ball or let it through, so the ballistic limit and the rules must not count
//! it as "not perforated" the way a ball that has come to rest or turned back is.

use serde::{Deserialize, Serialize};

/// The three outcomes of a run, decided from the ball's state at the end of the run (or at the reading's
/// time, for a run-length reading).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum End {
    /// The ball's centre is below the bottom face (docs/MODEL.md §7).
    Perforated,
    /// Not perforated, and the ball's velocity along its travel is ≤ 0: at rest or rebounding.
    Stopped,
    /// Not perforated, the ball still moving into the plate: undecided.
    Moving,
}

impl End {
    /// The outcome of a ball whose centre is below the bottom face (`perforated`) or not, moving at
    /// `v_travel_m_s` along its travel (positive = down, into the plate).
    pub fn of(perforated: bool, v_travel_m_s: f64) -> End {
        if perforated {
            End::Perforated
        } else if v_travel_m_s <= 0.0 {
            End::Stopped
        } else {
            End::Moving
        }
    }

    /// Whether the outcome decides perforation (perforated or stopped).
    pub fn decided(self) -> bool {
        self != End::Moving
    }

    /// Its name in files and tables: `perforated`, `stopped`, `moving`.
    pub fn name(self) -> &'static str {
        match self {
            End::Perforated => "perforated",
            End::Stopped => "stopped",
            End::Moving => "moving",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_outcomes() {
        assert_eq!(End::of(true, 30.0), End::Perforated);
        // A ball below the bottom face that is sent back up is still through the plate.
        assert_eq!(End::of(true, -1.0), End::Perforated);
        assert_eq!(End::of(false, -3.0), End::Stopped);
        assert_eq!(End::of(false, 0.0), End::Stopped);
        assert_eq!(End::of(false, 12.2), End::Moving);
        assert!(!End::Moving.decided() && End::Stopped.decided() && End::Perforated.decided());
        assert_eq!(
            serde_json::to_string(&End::Moving).expect("json"),
            "\"moving\""
        );
    }
}
