//! Shards: `--shard I/N` evaluates point (or realisation) j of a study when
//! `j mod N == I − 1`, I in 1..=N. Round robin keeps the shards' costs alike (neighbouring
//! points differ in one factor only) and lets `merge` interleave the shards' rows back into
//! study order without a row index: row r of shard I is point (I − 1) + r·N.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based shard number I.
    pub index: u64,
    /// Number of shards N.
    pub count: u64,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Whether point `j` (0-based, study order) belongs to this shard.
    pub fn owns(&self, j: u64) -> bool {
        j % self.count == self.index - 1
    }

    /// How many of `total` points this shard owns.
    pub fn len_of(&self, total: u64) -> u64 {
        let first = self.index - 1;
        if first >= total {
            0
        } else {
            (total - first).div_ceil(self.count)
        }
    }

    /// The study index of this shard's row `r`.
    pub fn point(&self, r: u64) -> u64 {
        self.index - 1 + r * self.count
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    /// `I/N` with 1 <= I <= N (a Slurm array `--array=1-N` passes its task id as I).
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("--shard `{s}` is not allowed: write I/N with whole numbers 1 <= I <= N, e.g. 2/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_points() {
        for total in [0u64, 1, 5, 60, 61] {
            for count in 1..=7u64 {
                let mut seen = vec![0u32; total as usize];
                for index in 1..=count {
                    let s = Shard { index, count };
                    let owned: Vec<u64> = (0..total).filter(|&j| s.owns(j)).collect();
                    assert_eq!(owned.len() as u64, s.len_of(total), "{s} of {total}");
                    for (r, &j) in owned.iter().enumerate() {
                        assert_eq!(s.point(r as u64), j);
                        seen[j as usize] += 1;
                    }
                }
                assert!(seen.iter().all(|&c| c == 1), "every point in exactly one shard");
            }
        }
    }

    #[test]
    fn parse_rejects_out_of_range() {
        assert_eq!("2/4".parse::<Shard>().unwrap(), Shard { index: 2, count: 4 });
        for bad in ["0/4", "5/4", "1/0", "1", "a/b", "-1/4"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains("--shard") && e.contains("1 <= I <= N"), "{e}");
        }
    }
}
