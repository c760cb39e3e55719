//! `ride-table --f F1,F2,... --n N1,N2,... --speed V --n-cut NC`: this crate's ISO 2631-1
//! weightings and ISO 8608 road PSDs at the given frequencies, as one JSON object on stdout,
//! for comparison with an independent implementation (the Python package
//! `suspension_tools.ridecomfort`, tests/python/test_ridecomfort.py).
//!
//! Output:
//! * `weightings.Wk`, `weightings.Wd`: `magnitude` = |W(j 2π f)| and `re`, `im` of W(j 2π f)
//!   at each `--f` [Hz] ([`Weighting::response`]); `num`, `den` = the analogue transfer
//!   function, descending powers of s ([`Weighting::transfer_function`]).
//! * `roads.A` … `roads.H`: `gd_n0` [m³]; `displacement_psd` = G_d(n) [m³] at each `--n`
//!   [cycle/m]; `temporal_psd` = G(f) = G_d(f/v)/v [m²/Hz] at each `--f` and `--speed` v
//!   [m/s]; `shaping_filter_psd` [m²/Hz] of the first-order road model with cut-off `--n-cut`
//!   [cycle/m] at each `--f` ([`RoadClass::shaping_filter_psd`]).
//!
//! Numbers are printed with Rust's shortest round-trip representation, so the values are the
//! crate's f64 results bit for bit. Exit status 2 with a message on a bad argument.

use ride::iso2631::Weighting;
use ride::iso8608::RoadClass;
use std::fmt::Write as _;
use std::process::ExitCode;

struct Args {
    f: Vec<f64>,
    n: Vec<f64>,
    speed: f64,
    n_cut: f64,
}

const USAGE: &str = "usage: ride-table --f F1,F2,... --n N1,N2,... --speed V --n-cut NC";

fn list(name: &str, s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|x| {
            x.trim()
                .parse::<f64>()
                .map_err(|e| format!("{name}: {x:?} is not a number ({e})"))
        })
        .collect()
}

fn parse(argv: &[String]) -> Result<Args, String> {
    let (mut f, mut n, mut speed, mut n_cut) = (None, None, None, None);
    let mut it = argv.iter();
    while let Some(flag) = it.next() {
        let value = it
            .next()
            .ok_or_else(|| format!("{flag} needs a value\n{USAGE}"))?;
        match flag.as_str() {
            "--f" => f = Some(list("--f", value)?),
            "--n" => n = Some(list("--n", value)?),
            "--speed" => speed = Some(list("--speed", value)?),
            "--n-cut" => n_cut = Some(list("--n-cut", value)?),
            _ => return Err(format!("unknown argument {flag:?}\n{USAGE}")),
        }
    }
    let one = |name: &str, v: Option<Vec<f64>>| match v.as_deref() {
        Some([x]) => Ok(*x),
        _ => Err(format!("{name} needs one number\n{USAGE}")),
    };
    Ok(Args {
        f: f.ok_or_else(|| format!("--f is missing\n{USAGE}"))?,
        n: n.ok_or_else(|| format!("--n is missing\n{USAGE}"))?,
        speed: one("--speed", speed)?,
        n_cut: one("--n-cut", n_cut)?,
    })
}

/// A JSON array of finite numbers (an error names `what` if one is not finite).
fn array(what: &str, xs: &[f64]) -> Result<String, String> {
    let mut s = String::from("[");
    for (i, x) in xs.iter().enumerate() {
        if !x.is_finite() {
            return Err(format!("{what}: value {i} is {x}, not a finite number"));
        }
        if i > 0 {
            s.push(',');
        }
        let _ = write!(s, "{x:?}");
    }
    s.push(']');
    Ok(s)
}

fn table(a: &Args) -> Result<String, String> {
    let mut out = String::from("{\"weightings\":{");
    for (i, (name, w)) in [("Wk", Weighting::Wk), ("Wd", Weighting::Wd)]
        .into_iter()
        .enumerate()
    {
        let h: Vec<_> = a.f.iter().map(|&f| w.response(f)).collect();
        let mag: Vec<f64> = h.iter().map(|z| z.norm()).collect();
        let re: Vec<f64> = h.iter().map(|z| z.re).collect();
        let im: Vec<f64> = h.iter().map(|z| z.im).collect();
        let (num, den) = w.transfer_function();
        if i > 0 {
            out.push(',');
        }
        let _ = write!(
            out,
            "\"{name}\":{{\"magnitude\":{},\"re\":{},\"im\":{},\"num\":{},\"den\":{}}}",
            array(name, &mag)?,
            array(name, &re)?,
            array(name, &im)?,
            array(name, &num)?,
            array(name, &den)?
        );
    }
    out.push_str("},\"roads\":{");
    for (i, c) in RoadClass::ALL.into_iter().enumerate() {
        let name = format!("{c:?}");
        let gd: Vec<f64> = a.n.iter().map(|&n| c.displacement_psd(n)).collect();
        let temporal: Vec<f64> =
            a.f.iter()
                .map(|&f| c.temporal_displacement_psd(f, a.speed))
                .collect();
        let shaped =
            a.f.iter()
                .map(|&f| c.shaping_filter_psd(f, a.speed, a.n_cut))
                .collect::<Result<Vec<f64>, _>>()
                .map_err(|e| e.to_string())?;
        if i > 0 {
            out.push(',');
        }
        let _ = write!(
            out,
            "\"{name}\":{{\"gd_n0\":{},\"displacement_psd\":{},\"temporal_psd\":{},\
             \"shaping_filter_psd\":{}}}",
            array(&name, &[c.gd_n0()])?
                .trim_start_matches('[')
                .trim_end_matches(']'),
            array(&name, &gd)?,
            array(&name, &temporal)?,
            array(&name, &shaped)?
        );
    }
    out.push_str("}}");
    Ok(out)
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    match parse(&argv).and_then(|a| table(&a)) {
        Ok(s) => {
            println!("{s}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("ride-table: {e}");
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn bad_arguments_are_errors() {
        assert!(parse(&args("--f 1,2 --n 0.1 --speed 16.6")).is_err());
        assert!(parse(&args("--f 1,x --n 0.1 --speed 16.6 --n-cut 0.01")).is_err());
        assert!(parse(&args("--f 1 --n 0.1 --speed 1,2 --n-cut 0.01")).is_err());
        assert!(parse(&args("--g 1 --n 0.1 --speed 16.6 --n-cut 0.01")).is_err());
        assert!(parse(&args("--f")).is_err());
        let a = parse(&args("--f 1 --n 0.1 --speed -1 --n-cut 0.01"));
        assert!(a.and_then(|a| table(&a)).is_err(), "a negative speed");
    }

    #[test]
    fn the_table_holds_the_crates_values() {
        let a = parse(&args("--f 1,4 --n 0.1 --speed 16.6 --n-cut 0.01"));
        let t = a.and_then(|a| table(&a)).unwrap_or_default();
        let wk1 = Weighting::Wk.magnitude(1.0);
        assert!(t.contains(&format!("\"magnitude\":[{wk1:?},")), "{t}");
        // G_d(n0) of class C at n = n0
        assert!(
            t.contains("\"C\":{\"gd_n0\":0.000256,\"displacement_psd\":[0.000256]"),
            "{t}"
        );
        for c in RoadClass::ALL {
            assert!(t.contains(&format!("\"{c:?}\":{{")), "{c:?}");
        }
    }
}
