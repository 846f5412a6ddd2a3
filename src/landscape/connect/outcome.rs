//! [`Outcome`]: what one connection attempt between two minima ended with,
//! stored as one word in `attempts.csv` ([`std::fmt::Display`]) and read
//! back by [`std::str::FromStr`].

use std::fmt;
use std::str::FromStr;

use crate::error::DsmError;

/// The outcome of one attempt to connect a pair of minima (a band, the
/// saddle searches from its maxima and the descents from the saddles).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Outcome {
    /// New transition states were stored and the pair is now in one
    /// connected component. Word `connected-<stored>`.
    Connected {
        /// Transition states stored by the attempt.
        stored: usize,
    },
    /// The band between the pair is flat: its profile spans at most the
    /// duplicate energy tolerance, and it was stored as a band join
    /// (transition state with this id, [`crate::landscape::TransitionState::is_band_join`])
    /// without refining a saddle. Word `band-join-<id>`.
    BandJoin(usize),
    /// New transition states were stored; the pair is still apart. Word
    /// `ts-stored-<stored>`.
    TsStored {
        /// Transition states stored by the attempt.
        stored: usize,
    },
    /// No transition state was stored, but the band's interior local minima
    /// relaxed to new minima (stepping stones for the gap search). Word
    /// `minima-stored-<stored>`.
    MinimaStored {
        /// Minima stored by the attempt.
        stored: usize,
    },
    /// Every first-order saddle found was already stored (the lowest such
    /// id). Word `ts-known-<id>`.
    TsKnown(usize),
    /// Every first-order saddle found descends on both sides into one
    /// minimum (the lowest such id). Word `descends-to-one-minimum-<id>`.
    DescendsToOneMinimum(usize),
    /// A descent from a first-order saddle did not end on a checked minimum.
    /// Word `descent-not-minimum`.
    DescentNotMinimum,
    /// No maximum of the band refined to a first-order saddle. Word `no-saddle`.
    NoSaddle,
    /// The relaxed band has no interior local maximum. Word `no-interior-maximum`.
    NoMaximum,
    /// The band relaxation failed (a non-finite energy or a numerical
    /// failure). Word `band-failed`.
    BandFailed,
    /// The two minima coincide within the distance tolerance. Word `ends-coincide`.
    EndsCoincide,
}

impl Outcome {
    /// True when the attempt stored at least one transition state (a band
    /// join included).
    pub fn stored_any(&self) -> bool {
        matches!(
            self,
            Self::Connected { .. } | Self::TsStored { .. } | Self::BandJoin(_)
        )
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Connected { stored } => write!(f, "connected-{stored}"),
            Self::BandJoin(id) => write!(f, "band-join-{id}"),
            Self::TsStored { stored } => write!(f, "ts-stored-{stored}"),
            Self::MinimaStored { stored } => write!(f, "minima-stored-{stored}"),
            Self::TsKnown(id) => write!(f, "ts-known-{id}"),
            Self::DescendsToOneMinimum(id) => write!(f, "descends-to-one-minimum-{id}"),
            Self::DescentNotMinimum => f.write_str("descent-not-minimum"),
            Self::NoSaddle => f.write_str("no-saddle"),
            Self::NoMaximum => f.write_str("no-interior-maximum"),
            Self::BandFailed => f.write_str("band-failed"),
            Self::EndsCoincide => f.write_str("ends-coincide"),
        }
    }
}

impl FromStr for Outcome {
    type Err = DsmError;

    /// Parses exactly the words written by `Display`; anything else (e.g.
    /// the free-form words of older databases) is an error naming the word.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let number = |prefix: &str| -> Option<usize> {
            let rest = s.strip_prefix(prefix)?;
            (!rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit()))
                .then(|| rest.parse().ok())
                .flatten()
        };
        let fixed = match s {
            "descent-not-minimum" => Some(Self::DescentNotMinimum),
            "no-saddle" => Some(Self::NoSaddle),
            "no-interior-maximum" => Some(Self::NoMaximum),
            "band-failed" => Some(Self::BandFailed),
            "ends-coincide" => Some(Self::EndsCoincide),
            _ => None,
        };
        fixed
            .or_else(|| number("connected-").map(|stored| Self::Connected { stored }))
            .or_else(|| number("ts-stored-").map(|stored| Self::TsStored { stored }))
            .or_else(|| number("minima-stored-").map(|stored| Self::MinimaStored { stored }))
            .or_else(|| number("ts-known-").map(Self::TsKnown))
            .or_else(|| number("band-join-").map(Self::BandJoin))
            .or_else(|| number("descends-to-one-minimum-").map(Self::DescendsToOneMinimum))
            .ok_or_else(|| DsmError::invalid(format!("'{s}' is not a connection outcome word")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_outcome_round_trips_and_is_a_csv_word() {
        let all = [
            Outcome::Connected { stored: 2 },
            Outcome::TsStored { stored: 1 },
            Outcome::MinimaStored { stored: 2 },
            Outcome::TsKnown(17),
            Outcome::BandJoin(3),
            Outcome::DescendsToOneMinimum(0),
            Outcome::DescentNotMinimum,
            Outcome::NoSaddle,
            Outcome::NoMaximum,
            Outcome::BandFailed,
            Outcome::EndsCoincide,
        ];
        for o in all {
            let w = o.to_string();
            assert!(!w.contains([',', '"', '\n', '\r']) && !w.is_empty(), "{w}");
            assert_eq!(w.parse::<Outcome>().unwrap(), o, "{w}");
        }
        for bad in [
            "",
            "connected",
            "connected-",
            "minima-stored",
            "ts-known-x",
            "ts-known-1-2",
            "band-join",
            "band-join--1",
            "split-at-3",
            "no-saddle-refined",
        ] {
            assert!(bad.parse::<Outcome>().is_err(), "{bad}");
        }
    }
}
