//! Solves a dumped stack problem and prints the answer as JSON.
//!
//! ```text
//! cargo run --release --example solve_stack -- PROBLEM.json [--deadline-us N] [--repeat N] [--method active-set|clarabel] [--delta D]
//! cargo run --release --example solve_stack -- --shaped N,M,SEED,LIMIT [--write FILE] [options as above]
//! ```
//!
//! `--repeat N` times N independent cold solves of the same problem.
//! `--shaped N,M,SEED,LIMIT` solves the paper-shaped synthetic stack
//! (`benches/common/paper_shaped.rs`: N joints with limits drawn in
//! `[LIMIT, 3·LIMIT)`, M obstacle-like rows, then 6, 12 and 3 task rows)
//! instead of a file; `--write FILE` also writes the problem solved as JSON
//! (for other solvers, e.g. `scripts/daqp_compare.py`).
//!
//! On bad input it exits with status 1 and one line on stderr that names the
//! file and what is wrong.

use std::io::Write;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use serde_json::json;
use taskstack::stack::{Method, Problem, SolveOptions};

#[path = "../benches/common/paper_shaped.rs"]
mod paper_shaped;

/// Where the problem comes from.
enum Source {
    File(String),
    Shaped {
        n: usize,
        m: usize,
        seed: u64,
        limit: f64,
    },
}

struct Args {
    source: Source,
    write: Option<String>,
    deadline_us: Option<u64>,
    repeat: usize,
    method: Method,
    delta: Option<f64>,
}

const USAGE: &str = "usage: solve_stack PROBLEM.json|--shaped N,M,SEED,LIMIT [--write FILE] [--deadline-us N] [--repeat N] [--method active-set|clarabel] [--delta D]";

fn parse_shaped(v: &str) -> Result<Source, String> {
    let bad = || format!("--shaped: `{v}` is not N,M,SEED,LIMIT");
    let parts: Vec<&str> = v.split(',').collect();
    let [n, m, seed, limit] = parts[..] else {
        return Err(bad());
    };
    let n: usize = n.parse().map_err(|_| bad())?;
    let limit: f64 = limit.parse().map_err(|_| bad())?;
    if n == 0 || !(limit.is_finite() && limit > 0.0) {
        return Err(bad());
    }
    Ok(Source::Shaped {
        n,
        m: m.parse().map_err(|_| bad())?,
        seed: seed.parse().map_err(|_| bad())?,
        limit,
    })
}

fn parse_args() -> Result<Args, String> {
    let mut path = None;
    let mut shaped = None;
    let mut write = None;
    let mut deadline_us = None;
    let mut repeat = 1;
    let mut method = Method::default();
    let mut delta = None;
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut value = |flag: &str| it.next().ok_or_else(|| format!("{flag} needs a value"));
        match arg.as_str() {
            "--deadline-us" => {
                let v = value("--deadline-us")?;
                deadline_us = Some(
                    v.parse()
                        .map_err(|_| format!("--deadline-us: `{v}` is not a whole number"))?,
                );
            }
            "--repeat" => {
                let v = value("--repeat")?;
                repeat = v
                    .parse()
                    .map_err(|_| format!("--repeat: `{v}` is not a whole number"))?;
                if repeat == 0 {
                    return Err("--repeat must be at least 1".into());
                }
            }
            "--method" => {
                method = match value("--method")?.as_str() {
                    "active-set" => Method::ActiveSet,
                    "clarabel" => Method::Clarabel,
                    other => return Err(format!("--method: `{other}` is not active-set or clarabel")),
                };
            }
            "--delta" => {
                let v = value("--delta")?;
                delta = Some(
                    v.parse::<f64>()
                        .ok()
                        .filter(|d| d.is_finite() && *d >= 0.0)
                        .ok_or_else(|| format!("--delta: `{v}` is not a nonnegative number"))?,
                );
            }
            "--shaped" => shaped = Some(parse_shaped(&value("--shaped")?)?),
            "--write" => write = Some(value("--write")?),
            "-h" | "--help" => return Err(USAGE.into()),
            other if other.starts_with("--") => return Err(format!("unknown option `{other}`")),
            other if path.is_none() => path = Some(other.to_string()),
            other => return Err(format!("unexpected argument `{other}`")),
        }
    }
    let source = match (path, shaped) {
        (Some(path), None) => Source::File(path),
        (None, Some(shaped)) => shaped,
        (Some(_), Some(_)) => return Err("give a PROBLEM.json or --shaped, not both".into()),
        (None, None) => return Err(USAGE.into()),
    };
    Ok(Args {
        source,
        write,
        deadline_us,
        repeat,
        method,
        delta,
    })
}

fn options(args: &Args) -> SolveOptions {
    let mut opts = match args.deadline_us {
        Some(us) => SolveOptions::within(Duration::from_micros(us)),
        None => SolveOptions::default(),
    }
    .with_method(args.method);
    if let Some(delta) = args.delta {
        opts.delta = delta;
    }
    opts
}

fn run() -> Result<serde_json::Value, String> {
    let args = parse_args()?;
    let (problem, name) = match &args.source {
        Source::File(path) => (
            Problem::from_file(path).map_err(|e| match e {
                taskstack::Error::Io { .. } => e.to_string(),
                _ => format!("{path}: {e}"),
            })?,
            path.clone(),
        ),
        &Source::Shaped { n, m, seed, limit } => (
            paper_shaped::shaped(n, m, seed, limit),
            format!("shaped n = {n}, m = {m}, seed {seed}, limit {limit}"),
        ),
    };
    if let Some(path) = &args.write {
        std::fs::write(path, problem.to_json()).map_err(|e| format!("cannot write {path}: {e}"))?;
    }
    let mut times = Vec::with_capacity(args.repeat);
    let mut solution = None;
    for _ in 0..args.repeat {
        let opts = options(&args);
        let t0 = Instant::now();
        let s = problem.solve(&opts).map_err(|e| format!("{name}: {e}"))?;
        times.push(t0.elapsed().as_secs_f64() * 1e6);
        solution = Some(s);
    }
    let solution = solution.expect("repeat is at least 1");
    let mut out = serde_json::to_value(&solution).expect("a solution serialises");
    if args.repeat > 1 {
        times.sort_by(f64::total_cmp);
        let pick = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
        out["timing"] = json!({"median_us": pick(0.5), "p99_us": pick(0.99), "max_us": pick(1.0)});
    }
    Ok(out)
}

fn main() -> ExitCode {
    match run() {
        Ok(out) => {
            // A closed stdout (`solve_stack … | head`) is an error, not a panic.
            match writeln!(std::io::stdout().lock(), "{out}") {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("solve_stack: cannot write the result: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Err(e) => {
            eprintln!("solve_stack: {e}");
            ExitCode::FAILURE
        }
    }
}
