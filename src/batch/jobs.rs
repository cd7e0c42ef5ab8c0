//! The job list of a batch run: the problem files in a deterministic order, and sharding.
//!
//! Order: paths sorted by their byte-wise `Path` ordering, duplicates removed. Shard `I/N`
//! (1-based) keeps the files at sorted index `j` with `j mod N = I − 1`, so shards `1/N … N/N`
//! partition the list: their union is the whole list and no file is in two shards.

use super::error::BatchError;
use std::path::PathBuf;
use std::str::FromStr;

/// One of `count` disjoint slices of a job list; `index` is 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, 1-based (`1 ≤ index ≤ count`).
    pub index: usize,
    /// Number of slices `N` (≥ 1).
    pub count: usize,
}

impl Shard {
    /// The whole list (`1/1`).
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Shard `index/count`: [`BatchError::BadShard`] unless `1 ≤ index ≤ count`.
    pub fn new(index: usize, count: usize) -> Result<Shard, BatchError> {
        if count == 0 || index == 0 || index > count {
            return Err(BatchError::BadShard(format!("{index}/{count}")));
        }
        Ok(Shard { index, count })
    }

    /// Whether the file at sorted position `j` (0-based) belongs to this shard.
    pub fn contains(&self, j: usize) -> bool {
        j % self.count == self.index - 1
    }
}

impl FromStr for Shard {
    type Err = BatchError;
    /// Parses `I/N` with `1 ≤ I ≤ N`.
    fn from_str(s: &str) -> Result<Shard, BatchError> {
        let bad = || BatchError::BadShard(s.to_string());
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let i: usize = i.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n).map_err(|_| bad())
    }
}

/// The sorted, de-duplicated list of `paths`, restricted to `shard`.
pub fn job_list(paths: &[PathBuf], shard: Shard) -> Vec<PathBuf> {
    let mut sorted: Vec<PathBuf> = paths.to_vec();
    sorted.sort();
    sorted.dedup();
    sorted
        .into_iter()
        .enumerate()
        .filter(|(j, _)| shard.contains(*j))
        .map(|(_, p)| p)
        .collect()
}

/// Output directory names for `files` (in the given order): the file stem, with `-2`, `-3`, …
/// appended to later files whose stem is already taken, so every problem gets its own directory.
pub fn output_names(files: &[PathBuf]) -> Vec<String> {
    let mut taken = std::collections::BTreeSet::new();
    files
        .iter()
        .map(|f| {
            let stem = f
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .filter(|s| !s.is_empty())
                .unwrap_or_else(|| "problem".into());
            let mut name = stem.clone();
            let mut k = 2;
            while !taken.insert(name.clone()) {
                name = format!("{stem}-{k}");
                k += 1;
            }
            name
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paths(names: &[&str]) -> Vec<PathBuf> {
        names.iter().map(PathBuf::from).collect()
    }

    #[test]
    fn shard_parsing_rejects_out_of_range() {
        assert_eq!(
            "2/3".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 3 }
        );
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "1/2/3", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_partition_the_sorted_list() {
        let all = paths(&[
            "e.toml", "a.toml", "c.toml", "b.toml", "d.toml", "a.toml", "f.toml", "g.toml",
        ]);
        let whole = job_list(&all, Shard::ALL);
        assert_eq!(
            whole,
            paths(&["a.toml", "b.toml", "c.toml", "d.toml", "e.toml", "f.toml", "g.toml"])
        );
        for n in 1..=9 {
            let mut union: Vec<PathBuf> = (1..=n)
                .flat_map(|i| job_list(&all, Shard::new(i, n).unwrap()))
                .collect();
            let count = union.len();
            union.sort();
            union.dedup();
            assert_eq!(count, union.len(), "a file in two shards for N = {n}");
            assert_eq!(union, whole, "N = {n}");
        }
        // Shard 2/3 of a..g (indices 0..6) is indices 1 and 4: b and e.
        assert_eq!(
            job_list(&all, Shard::new(2, 3).unwrap()),
            paths(&["b.toml", "e.toml"])
        );
    }

    #[test]
    fn output_names_are_unique() {
        let names = output_names(&paths(&[
            "x/AC1.toml",
            "y/AC1.toml",
            "AC1-2.toml",
            "z/AC1.toml",
        ]));
        assert_eq!(names, vec!["AC1", "AC1-2", "AC1-2-2", "AC1-3"]);
    }
}
