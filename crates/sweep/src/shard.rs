//! Deterministic shards of a task list: shard `I/N` (1 ≤ I ≤ N) holds the tasks whose id `t`
//! has `t mod N = I − 1`. Round robin rather than contiguous blocks, so that tasks of
//! different cost (a zipped axis of box sizes, say) spread evenly over the shards; the split
//! depends on the task ids only, so every machine that runs shard `I/N` runs the same tasks.

use crate::SweepError;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Shard `index` of `count` (both from 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, 1 ≤ index ≤ count.
    pub index: u64,
    /// How many shards.
    pub count: u64,
}

impl Shard {
    /// Whether task `id` belongs to this shard.
    ///
    /// ```
    /// use granlift_sweep::Shard;
    /// let s: Shard = "2/3".parse().unwrap();
    /// assert!(s.contains(1) && s.contains(4) && !s.contains(2));
    /// ```
    pub fn contains(&self, id: usize) -> bool {
        id as u64 % self.count == self.index - 1
    }

    /// The shard of `count` that holds task `id`.
    pub fn of(id: usize, count: u64) -> Self {
        Self {
            index: id as u64 % count.max(1) + 1,
            count: count.max(1),
        }
    }
}

impl FromStr for Shard {
    type Err = SweepError;
    fn from_str(s: &str) -> Result<Self, SweepError> {
        let bad = || SweepError::Shard(s.to_string());
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if index < 1 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_tasks() {
        for count in 1..=7u64 {
            for id in 0..50usize {
                let holders: Vec<u64> = (1..=count)
                    .filter(|&i| Shard { index: i, count }.contains(id))
                    .collect();
                assert_eq!(holders, [Shard::of(id, count).index]);
            }
        }
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "-1/2", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert_eq!("3/3".parse::<Shard>().unwrap().to_string(), "3/3");
    }
}
