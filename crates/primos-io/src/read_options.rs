//! What a reader of SPEC §11 is asked for beyond the files: the LeRobot feature, the episodes
//! and task to keep, the bag topic, an AMC's skeleton and rate. CSV and JSON ignore them.

use super::error::{IoError, Location, Problem, Result};

/// Choices of the LeRobot and bag readers (`--lerobot-key`, `--episodes`, `--task`, `--topic`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    /// The LeRobot float vector feature read as the values (default `observation.state`).
    pub lerobot_key: Option<String>,
    /// The LeRobot episodes kept (by `episode_index`), all when `None`.
    pub episodes: Option<EpisodeSet>,
    /// Only the LeRobot episodes whose task is this text.
    pub task: Option<String>,
    /// The bag topic of the JointState messages (default: the only JointState topic).
    pub topic: Option<String>,
    /// The ASF an AMC motion is on (`--skeleton`); else the one beside it is found.
    pub skeleton: Option<super::amc::SkeletonText>,
    /// AMC frames per second (`--fps`, default 120).
    pub fps: Option<f64>,
}

/// The LeRobot feature read when none is named.
pub const DEFAULT_LEROBOT_KEY: &str = "observation.state";

impl ReadOptions {
    /// The LeRobot feature to read.
    pub fn lerobot_key(&self) -> &str {
        self.lerobot_key.as_deref().unwrap_or(DEFAULT_LEROBOT_KEY)
    }
    /// `true` when episode `index` is kept by `--episodes`.
    pub fn keeps_episode(&self, index: u64) -> bool {
        self.episodes.as_ref().is_none_or(|set| set.contains(index))
    }
}

/// Episode indices as ranges (`0-9,15,20-22`), each inclusive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EpisodeSet(Vec<(u64, u64)>);

impl EpisodeSet {
    /// Parses `LIST`: comma-separated indices or inclusive ranges `a-b` (a ≤ b).
    pub fn parse(text: &str) -> Result<Self> {
        let bad = |item: &str, why: &str| {
            IoError::content(
                "--episodes",
                Location::default(),
                Problem::BadList {
                    item: item.to_string(),
                    why: why.to_string(),
                },
            )
        };
        let mut ranges = Vec::new();
        for item in text.split(',').map(str::trim) {
            if item.is_empty() {
                return Err(bad(item, "an empty entry (two commas, or one at an end)"));
            }
            let number = |s: &str| {
                s.trim()
                    .parse::<u64>()
                    .map_err(|_| bad(item, "not an episode index (a whole number ≥ 0)"))
            };
            let range = match item.split_once('-') {
                Some((a, b)) => (number(a)?, number(b)?),
                None => {
                    let n = number(item)?;
                    (n, n)
                }
            };
            if range.0 > range.1 {
                return Err(bad(item, "a range must go up (a-b with a ≤ b)"));
            }
            ranges.push(range);
        }
        Ok(Self(ranges))
    }

    /// `true` when `index` is in one of the ranges.
    pub fn contains(&self, index: u64) -> bool {
        self.0.iter().any(|&(a, b)| (a..=b).contains(&index))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn episode_lists_take_indices_and_ranges() {
        let s = EpisodeSet::parse("0-2, 7,10-10").unwrap();
        let kept: Vec<u64> = (0..12).filter(|&i| s.contains(i)).collect();
        assert_eq!(kept, [0, 1, 2, 7, 10]);
        for (bad, words) in [
            ("3-1", "must go up"),
            ("1,,2", "empty entry"),
            ("x", "not an episode index"),
            ("-1", "not an episode index"),
        ] {
            let e = EpisodeSet::parse(bad).unwrap_err().to_string();
            assert!(e.contains(words), "{bad}: {e}");
        }
        let o = ReadOptions::default();
        assert_eq!(o.lerobot_key(), "observation.state");
        assert!(o.keeps_episode(99));
    }
}
