//! `docs/configuration.md`'s settings table is checked against the code:
//! every setting of `Config` has a row, with its environment variable and
//! its default as `Config::default()` has it, and no row names a setting
//! the code does not have.

use rrtformer::http::config::{Config, ENV_VARS};
use serde_json::Value;

/// The table's rows: (setting names, env cell, default cell).
fn rows() -> Vec<(Vec<String>, String, String)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/configuration.md");
    let text = std::fs::read_to_string(path).unwrap();
    let section = text
        .split("## Settings")
        .nth(1)
        .expect("a Settings section")
        .split("\n## ")
        .next()
        .unwrap()
        .to_string();
    section
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').skip(1).map(str::trim).collect();
            let names = cells[0]
                .split(" / ")
                .map(|n| n.trim_matches('`').to_string())
                .collect();
            (names, cells[1].to_string(), cells[3].to_string())
        })
        .collect()
}

/// Whether the default cell says `value`: the number (possibly as `a²` or
/// `b³`), the string (`""` when empty), the list joined by commas (`none`
/// when empty).
fn says(cell: &str, value: &Value) -> bool {
    match value {
        Value::Number(n) => {
            let n = n.as_f64().unwrap();
            let leading: String = cell.chars().take_while(|c| c.is_ascii_digit()).collect();
            let power = |sign: char, p: i32| {
                cell.split(sign)
                    .next()
                    .and_then(|s| {
                        let base: String =
                            s.chars().rev().take_while(|c| c.is_ascii_digit()).collect();
                        base.chars().rev().collect::<String>().parse::<f64>().ok()
                    })
                    .is_some_and(|b| b.powi(p) == n)
            };
            leading.parse::<f64>().is_ok_and(|v| v == n) || power('²', 2) || power('³', 3)
        }
        Value::String(s) if s.is_empty() => cell.contains("`\"\"`"),
        Value::String(s) => cell.contains(s.as_str()),
        Value::Array(items) if items.is_empty() => cell.starts_with("none"),
        Value::Array(items) => {
            let joined: Vec<&str> = items.iter().filter_map(Value::as_str).collect();
            cell.contains(&format!("`{}`", joined.join(",")))
        }
        _ => false,
    }
}

#[test]
fn every_setting_has_a_true_row() {
    let defaults = serde_json::to_value(Config::default()).unwrap();
    let defaults = defaults.as_object().unwrap();
    let rows = rows();
    assert!(rows.len() >= 20, "{} rows", rows.len());
    let mut wrong = Vec::new();
    for (key, value) in defaults {
        let Some((_, env_cell, default_cell)) = rows.iter().find(|(n, _, _)| n.contains(key))
        else {
            wrong.push(format!("{key}: no row"));
            continue;
        };
        let env = ENV_VARS.iter().find(|(_, k)| k == key).map(|(e, _)| *e);
        let Some(env) = env else {
            wrong.push(format!("{key}: no environment variable in ENV_VARS"));
            continue;
        };
        // A shared row may shorten the second variable (`…_2D` / `_3D`).
        let suffix = &env[env.rfind('_').unwrap()..];
        if !(env_cell.contains(env) || env_cell.contains(&format!("`{suffix}`"))) {
            wrong.push(format!("{key}: row lacks {env}"));
        }
        if !says(default_cell, value) {
            wrong.push(format!(
                "{key}: default {value} but the row says {default_cell:?}"
            ));
        }
    }
    for (names, _, _) in &rows {
        for n in names {
            if !defaults.contains_key(n) {
                wrong.push(format!("row names {n:?}, which Config does not have"));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "docs/configuration.md:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_default_check_can_fail() {
    assert!(says("64", &Value::from(64)));
    assert!(!says("65", &Value::from(64)));
    assert!(says("4096² / 256³", &Value::from(16_777_216u64)));
    assert!(!says("`/a,/b`", &serde_json::json!(["/a", "/b", "/c"])));
}
