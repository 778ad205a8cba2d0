//! Parsers for the command line's small languages: `--via "z=0.5,DOF=VALUE,…[,var=V]"` and
//! `--size WIDTHxHEIGHT`.

use crate::math::conditioning::{DEFAULT_VIA_VARIANCE, ViaPoint};

use super::CliError;

/// Parses one `--via` specification against the model's DoF names.
pub fn parse_via(spec: &str, dofs: &[String]) -> Result<ViaPoint, CliError> {
    let usage = |what: String| {
        CliError::Usage(format!(
            "--via \"{spec}\": {what} (expected \"z=PHASE,DOF=VALUE,…[,var=V]\")"
        ))
    };
    let mut phase = None;
    let mut variance = DEFAULT_VIA_VARIANCE;
    let mut values = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((key, value)) = part.split_once('=') else {
            return Err(usage(format!("'{part}' is not KEY=VALUE")));
        };
        let (key, value) = (key.trim(), value.trim());
        let number: f64 = value
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| usage(format!("'{value}' is not a finite number")))?;
        match key {
            "z" => phase = Some(number),
            "var" => variance = number,
            name => {
                let Some(i) = dofs.iter().position(|d| d == name) else {
                    return Err(usage(format!(
                        "'{name}' is not a DoF of the model (DoFs: {})",
                        dofs.join(", ")
                    )));
                };
                if values.iter().any(|(j, _)| *j == i) {
                    return Err(usage(format!("'{name}' is given twice")));
                }
                values.push((i, number));
            }
        }
    }
    let Some(phase) = phase else {
        return Err(usage("the phase z is missing".into()));
    };
    if values.is_empty() {
        return Err(usage("no DoF value is given".into()));
    }
    Ok(ViaPoint::new(phase, values, variance)?)
}

/// Parses `--size WIDTHxHEIGHT` (pixels, each between 16 and 8192): of images and windows.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got {s:?}"))?;
    let side = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (16..=8192).contains(v))
            .ok_or_else(|| format!("{v:?} is not a whole number between 16 and 8192"))
    };
    Ok((side(w)?, side(h)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("1280x720"), Ok((1280, 720)));
        assert_eq!(parse_size("640X480"), Ok((640, 480)));
        assert!(parse_size("1280").unwrap_err().contains("WIDTHxHEIGHT"));
        assert!(parse_size("10x720").unwrap_err().contains("between"));
        assert!(parse_size("1280x-5").unwrap_err().contains("between"));
        assert!(parse_size("1e3x720").is_err());
    }

    #[test]
    fn parses_and_rejects() {
        let dofs = vec!["a".to_string(), "b".to_string()];
        let v = parse_via("z=0.5, b=1.5, var=0.01", &dofs).unwrap();
        assert_eq!(
            (v.phase, v.values.clone(), v.variance),
            (0.5, vec![(1, 1.5)], 0.01)
        );
        assert_eq!(
            parse_via("z=1,a=0", &dofs).unwrap().variance,
            DEFAULT_VIA_VARIANCE
        );
        assert!(
            parse_via("a=1", &dofs)
                .unwrap_err()
                .to_string()
                .contains("phase z is missing")
        );
        assert!(parse_via("z=0.5", &dofs).is_err());
        assert!(
            parse_via("z=0.5,c=1", &dofs)
                .unwrap_err()
                .to_string()
                .contains("not a DoF")
        );
        assert!(parse_via("z=2,a=1", &dofs).is_err());
        assert!(parse_via("z=0.5,a=x", &dofs).is_err());
        assert!(parse_via("z=0.5,a", &dofs).is_err());
    }
}
