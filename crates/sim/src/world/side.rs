//! The two teams of the game. In the two-sided game (docs/model.md §9) both learn, and a
//! side names which team a run's networks, an exploit run's frozen policy or a score belong to;
//! in the joint agent layout the pursuers come first (side index 0), then the evaders (1).

use std::fmt;
use std::str::FromStr;

/// A team of the game.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The n pursuers.
    Pursuers,
    /// The m evaders.
    Evaders,
}

impl Side {
    /// Both sides, in the joint layout's order.
    pub const ALL: [Side; 2] = [Side::Pursuers, Side::Evaders];

    /// The side's index in the joint layout (`ScenarioConfig::agent_sides`): 0 or 1.
    pub fn index(self) -> usize {
        match self {
            Side::Pursuers => 0,
            Side::Evaders => 1,
        }
    }

    /// The side of joint-layout index `index`, if there is one.
    pub fn from_index(index: usize) -> Option<Side> {
        Side::ALL.get(index).copied()
    }

    /// `pursuers` or `evaders`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Pursuers => "pursuers",
            Side::Evaders => "evaders",
        }
    }

    /// The other team.
    pub fn other(self) -> Side {
        match self {
            Side::Pursuers => Side::Evaders,
            Side::Evaders => Side::Pursuers,
        }
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Side {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Side::ALL
            .into_iter()
            .find(|side| side.name() == s)
            .ok_or_else(|| format!("unknown side `{s}`: expected pursuers or evaders"))
    }
}

#[cfg(test)]
mod tests {
    use super::Side;

    #[test]
    fn names_and_indices_round_trip() {
        for side in Side::ALL {
            assert_eq!(side.name().parse::<Side>(), Ok(side));
            assert_eq!(Side::from_index(side.index()), Some(side));
            assert_eq!(side.other().other(), side);
        }
        assert_eq!(Side::Evaders.index(), 1);
        assert!("wall".parse::<Side>().unwrap_err().contains("`wall`"));
        assert_eq!(Side::from_index(2), None);
    }
}
