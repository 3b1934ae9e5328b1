//! Every policy shipped in `policies/` scores what its contract and README say it scores:
//! `signbot [--body B] evaluate --sign NAME --controller policy|retarget` on each one,
//! against the contract's `results` (to 1e-6) and README's tables (to their one decimal).

mod common;

use common::*;
use serde_json::Value;
use std::path::Path;

/// A shipped policy: its sign, its body, whether the sign is the built-in lexicon's, its
/// contract's results.
struct Shipped {
    sign: String,
    body: String,
    lexicon: bool,
    score: f64,
    retarget_score: f64,
}

/// Every `policies/SIGN/policy.yaml` (signbot's body) and `policies/SIGN/BODY/policy.yaml`.
fn shipped() -> Vec<Shipped> {
    let policies = root().join("policies");
    let mut found = Vec::new();
    let read = |path: &Path, sign: &str, body: &str| {
        let text = std::fs::read_to_string(path).unwrap();
        let c: serde_yaml::Value = serde_yaml::from_str(&text).unwrap();
        assert_eq!(c["sign"].as_str(), Some(sign), "{}", path.display());
        assert_eq!(c["body"]["name"].as_str(), Some(body), "{}", path.display());
        let r = &c["results"];
        let sign_file = c["reference"]["sign_file"].as_str().unwrap();
        Shipped {
            sign: sign.to_owned(),
            body: body.to_owned(),
            lexicon: sign_file.starts_with("built-in lexicon/"),
            score: r["score"].as_f64().unwrap(),
            retarget_score: r["retarget_score"].as_f64().unwrap(),
        }
    };
    for sign in std::fs::read_dir(&policies).unwrap() {
        let dir = sign.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        let name = dir.file_name().unwrap().to_str().unwrap().to_owned();
        if dir.join("policy.yaml").is_file() {
            found.push(read(&dir.join("policy.yaml"), &name, "signbot"));
        }
        for body in std::fs::read_dir(&dir).unwrap() {
            let sub = body.unwrap().path();
            if sub.join("policy.yaml").is_file() {
                let b = sub.file_name().unwrap().to_str().unwrap().to_owned();
                found.push(read(&sub.join("policy.yaml"), &name, &b));
            }
        }
    }
    found.sort_by(|a, b| (&a.body, &a.sign).cmp(&(&b.body, &b.sign)));
    found
}

/// README's (retargeting, policy) for `sign` from the table whose first header cell is
/// `first_cell` (`sign`, `sign on GR1T2`, `sign on G1`).
fn readme_row(readme: &str, first_cell: &str, sign: &str) -> (f64, f64) {
    let header = format!("| {first_cell} | retargeting | policy |");
    let table = readme
        .split(&header)
        .nth(1)
        .unwrap_or_else(|| panic!("README has no table headed `{header}`"));
    // The rest of the header line, then the table's rows up to its end.
    let row = table
        .lines()
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .find(|l| {
            let cell = l.trim_start_matches('|').split('|').next().unwrap_or("");
            cell.trim().trim_end_matches('²') == sign
        })
        .unwrap_or_else(|| panic!("README's `{first_cell}` table has no row for {sign}"));
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    (cells[2].parse().unwrap(), cells[3].parse().unwrap())
}

#[test]
fn every_shipped_policy_scores_what_its_contract_and_readme_say() {
    let all = shipped();
    let names: Vec<String> = all
        .iter()
        .map(|p| format!("{}/{}", p.body, p.sign))
        .collect();
    // The five signs, the two moving letters and the lexicon's 20 most frequent (18 besides
    // YES and MOTHER) on signbot's body; no robot's (on the targets through the servo's
    // inverse no run kept a policy: README): a policy deleted or added without its README
    // row fails here.
    assert_eq!(
        names,
        [
            "signbot/above",
            "signbot/bathroom",
            "signbot/book",
            "signbot/car",
            "signbot/deaf_1",
            "signbot/eat_1",
            "signbot/eat_2",
            "signbot/father",
            "signbot/fs-j",
            "signbot/fs-z",
            "signbot/i_love_you",
            "signbot/me",
            "signbot/money_2",
            "signbot/mother",
            "signbot/oh_i_see",
            "signbot/parents",
            "signbot/sleep",
            "signbot/snow",
            "signbot/teach_2",
            "signbot/thank_you",
            "signbot/want_2",
            "signbot/water",
            "signbot/work",
            "signbot/yes",
            "signbot/you",
        ]
    );
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    for p in &all {
        let score = |controller: &str| -> Value {
            signbot_json(&[
                "--body",
                &p.body,
                "evaluate",
                "--sign",
                &p.sign,
                "--controller",
                controller,
                "--json",
            ])
        };
        let (policy, retarget) = (score("policy"), score("retarget"));
        let what = format!("{} on {}", p.sign, p.body);
        assert_eq!(policy["controller"], "policy", "{what}: {policy}");
        let (got_p, got_r) = (
            policy["score"].as_f64().unwrap(),
            retarget["score"].as_f64().unwrap(),
        );
        assert!(
            (got_p - p.score).abs() < 1e-6 * p.score,
            "{what}: the policy scores {got_p}, its contract says {}",
            p.score
        );
        assert!(
            (got_r - p.retarget_score).abs() < 1e-6 * p.retarget_score,
            "{what}: retargeting scores {got_r}, the contract says {}",
            p.retarget_score
        );
        let table = match p.body.as_str() {
            "signbot" if p.lexicon => "lexicon sign",
            "signbot" => "sign",
            "gr1t2" => "sign on GR1T2",
            "g1" => "sign on G1",
            other => panic!("no README table for body {other}"),
        };
        let (readme_r, readme_p) = readme_row(&readme, table, &p.sign);
        assert!(
            (readme_p - got_p).abs() <= 0.05 + 1e-9 && (readme_r - got_r).abs() <= 0.05 + 1e-9,
            "{what}: README says retargeting {readme_r} / policy {readme_p}, measured {got_r:.2} / {got_p:.2}"
        );
        // The policy helps: it never scores below retargeting on the body it was trained for.
        assert!(
            got_p > got_r,
            "{what}: policy {got_p} <= retargeting {got_r}"
        );
    }
}
