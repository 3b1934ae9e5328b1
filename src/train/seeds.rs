//! The paper's table of learned policies over several seeds (its Table 3): each sign trained
//! once per seed, the policy's mean ± sample standard deviation beside ideal retargeting and
//! the paper's own numbers (behind `signbot evaluate --seeds`).

use super::EVAL_STEPS;
use crate::policy::contract::Results;
use serde::Serialize;

/// The paper's final table (Table 3): ideal retargeting and learned policies, out of 2000.
pub const PAPER: [(&str, f64, f64, f64); 5] = [
    ("above", 1976.0, 1838.0, 13.0),
    ("snow", 1961.0, 1840.0, 9.0),
    ("father", 1954.0, 1568.0, 41.0),
    ("mother", 1961.0, 1685.0, 16.0),
    ("yes", 1967.0, 1780.0, 16.0),
];

/// One sign's row: its runs and, for the paper's signs, the paper's numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeedRow {
    /// The sign.
    pub sign: String,
    /// Ideal retargeting's score (the last run's; it does not depend on the seed).
    pub retarget: f64,
    /// The policy's score per seed.
    pub scores: Vec<f64>,
    /// Mean of `scores`.
    pub mean: f64,
    /// Sample standard deviation of `scores` (0 for one seed).
    pub std: f64,
    /// Samples each run trained on (the last run's).
    pub samples: u64,
    /// Wall time of each run (s).
    pub wall_s: Vec<f64>,
    /// The paper's retargeting score.
    pub paper_retarget: Option<f64>,
    /// The paper's policy mean.
    pub paper_policy_mean: Option<f64>,
    /// The paper's policy standard deviation.
    pub paper_policy_std: Option<f64>,
}

/// The whole table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeedTable {
    /// Physics steps each score is over.
    pub steps: usize,
    /// Seeds per sign (0..seeds).
    pub seeds: u64,
    /// One row per sign, in the order asked.
    pub rows: Vec<SeedRow>,
}

/// Mean and sample standard deviation (0 for fewer than two values).
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let std = if values.len() > 1 {
        (values.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (values.len() - 1) as f64).sqrt()
    } else {
        0.0
    };
    (mean, std)
}

impl SeedRow {
    /// The row of `sign` from its runs' results (at least one), in seed order.
    pub fn from_results(sign: &str, runs: &[Results]) -> SeedRow {
        let scores: Vec<f64> = runs.iter().map(|r| r.score).collect();
        let (mean, std) = mean_std(&scores);
        let last = runs.last().expect("a row has at least one run");
        let paper = PAPER.iter().find(|p| p.0 == sign);
        SeedRow {
            sign: sign.to_owned(),
            retarget: last.retarget_score,
            scores,
            mean,
            std,
            samples: last.samples,
            wall_s: runs.iter().map(|r| r.wall_s).collect(),
            paper_retarget: paper.map(|p| p.1),
            paper_policy_mean: paper.map(|p| p.2),
            paper_policy_std: paper.map(|p| p.3),
        }
    }
}

impl SeedTable {
    /// Trains each of `names` with seeds `0..seeds` (at least 1) by calling `train(sign, seed)`,
    /// sign after sign and each sign's seeds in order, and gathers the results. The first
    /// error stops it.
    pub fn build<E>(
        names: &[String],
        seeds: u64,
        mut train: impl FnMut(&str, u64) -> Result<Results, E>,
    ) -> Result<SeedTable, E> {
        let mut rows = Vec::new();
        for name in names {
            let runs = (0..seeds.max(1))
                .map(|seed| train(name, seed))
                .collect::<Result<Vec<_>, E>>()?;
            rows.push(SeedRow::from_results(name, &runs));
        }
        Ok(SeedTable {
            steps: EVAL_STEPS,
            seeds,
            rows,
        })
    }

    /// The table in Markdown, with the paper's columns filled for the paper's signs.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "| sign | retargeting | policy (mean ± std, {} seed(s)) | policy / retargeting | samples per run | paper: retargeting | paper: policy | paper: ratio |\n|---|---:|---:|---:|---:|---:|---:|---:|\n",
            self.seeds
        );
        for r in &self.rows {
            let paper = match (r.paper_retarget, r.paper_policy_mean, r.paper_policy_std) {
                (Some(a), Some(m), Some(d)) => {
                    format!("{a:.0} | {m:.0} ± {d:.0} | {:.3}", m / a)
                }
                _ => "– | – | –".into(),
            };
            // A sweep's table can lack runs that have not finished: say how many it has.
            let partial = if r.scores.len() as u64 == self.seeds {
                String::new()
            } else {
                format!(" ({} of {})", r.scores.len(), self.seeds)
            };
            s.push_str(&format!(
                "| {} | {:.1} | {:.1} ± {:.1}{partial} | {:.4} | {} | {paper} |\n",
                r.sign,
                r.retarget,
                r.mean,
                r.std,
                r.mean / r.retarget,
                r.samples
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run's results with the fields the table reads.
    fn results(score: f64, retarget: f64, samples: u64, wall_s: f64) -> Results {
        Results {
            score,
            retarget_score: retarget,
            robots: Vec::new(),
            initial_score: 0.0,
            final_score: score,
            steps: EVAL_STEPS,
            samples,
            wall_s,
            best_update: 0,
            seed: 0,
        }
    }

    #[test]
    fn mean_and_sample_std() {
        let (mean, std) = mean_std(&[1.0, 2.0, 3.0, 6.0]);
        assert_eq!(mean, 3.0);
        // Sample (n - 1): sqrt(14 / 3); the population std would be sqrt(14 / 4).
        assert!((std - (14.0f64 / 3.0).sqrt()).abs() < 1e-12, "{std}");
        assert_eq!(mean_std(&[1500.0]), (1500.0, 0.0));
    }

    #[test]
    fn trains_every_sign_and_seed_in_order() {
        let names = vec!["yes".to_string(), "fs-a".to_string()];
        let mut calls = Vec::new();
        let table = SeedTable::build(&names, 3, |sign, seed| {
            calls.push((sign.to_string(), seed));
            let base = if sign == "yes" { 1800.0 } else { 1000.0 };
            Ok::<_, ()>(results(
                base + 10.0 * seed as f64,
                1900.0 + seed as f64,
                4096,
                60.0 + seed as f64,
            ))
        })
        .unwrap();
        let expected: Vec<(String, u64)> = ["yes", "fs-a"]
            .iter()
            .flat_map(|s| (0..3).map(move |k| (s.to_string(), k)))
            .collect();
        assert_eq!(calls, expected);
        assert_eq!((table.steps, table.seeds), (EVAL_STEPS, 3));
        let yes = &table.rows[0];
        assert_eq!(yes.sign, "yes");
        assert_eq!(yes.scores, [1800.0, 1810.0, 1820.0]);
        assert_eq!((yes.mean, yes.std), (1810.0, 10.0));
        assert_eq!((yes.retarget, yes.samples), (1902.0, 4096));
        assert_eq!(yes.wall_s, [60.0, 61.0, 62.0]);
        assert_eq!(table.rows[1].mean, 1010.0);
    }

    #[test]
    fn one_seed_has_no_spread() {
        let names = vec!["snow".to_string()];
        let t = SeedTable::build(&names, 1, |_, _| {
            Ok::<_, ()>(results(1700.0, 1950.0, 8, 1.0))
        })
        .unwrap();
        assert_eq!((t.rows[0].mean, t.rows[0].std), (1700.0, 0.0));
    }

    #[test]
    fn the_first_error_stops_training() {
        let names = vec!["yes".to_string(), "snow".to_string()];
        let mut runs = 0;
        let r = SeedTable::build(&names, 2, |sign, seed| {
            runs += 1;
            if (sign, seed) == ("yes", 1) {
                Err("diverged")
            } else {
                Ok(results(1.0, 1.0, 1, 1.0))
            }
        });
        assert_eq!(r, Err("diverged"));
        assert_eq!(runs, 2);
    }

    #[test]
    fn markdown_has_paper_columns_only_for_the_papers_signs() {
        let names = vec!["yes".to_string(), "fs-a".to_string()];
        let t = SeedTable::build(&names, 2, |sign, seed| {
            let score = if sign == "yes" { 1700.0 } else { 900.0 } + 20.0 * seed as f64;
            Ok::<_, ()>(results(score, 1960.0, 2048, 1.0))
        })
        .unwrap();
        let md = t.markdown();
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines.len(), 4, "{md}");
        assert!(lines[0].starts_with("| sign | retargeting | policy (mean ± std, 2 seed(s)) |"));
        assert_eq!(lines[1], "|---|---:|---:|---:|---:|---:|---:|---:|");
        // The paper's yes: 1967 retargeting, 1780 ± 16 policy, ratio 0.905.
        assert_eq!(
            lines[2],
            "| yes | 1960.0 | 1710.0 ± 14.1 | 0.8724 | 2048 | 1967 | 1780 ± 16 | 0.905 |"
        );
        assert_eq!(
            lines[3],
            "| fs-a | 1960.0 | 910.0 ± 14.1 | 0.4643 | 2048 | – | – | – |"
        );
        let json = serde_json::to_value(&t).unwrap();
        assert_eq!(json["rows"][0]["paper_policy_mean"], 1780.0);
        assert!(json["rows"][1]["paper_policy_mean"].is_null());
    }
}
