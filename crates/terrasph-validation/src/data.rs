//! Reference data: two-column CSV series (`#` comment lines carry the source, one header
//! line of column names) and linear interpolation in them.

use std::path::Path;

use crate::ValidationError;

/// A reference series: (x, y) points sorted by x, and the source lines of its header.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RefSeries {
    /// File name.
    pub file: String,
    /// The `#` comment lines (source and scaling), without the `#`.
    pub source: Vec<String>,
    /// (x, y) points, sorted by x.
    pub points: Vec<(f64, f64)>,
}

/// Read a two-column series from a CSV file.
pub fn read_series(path: &Path) -> Result<RefSeries, ValidationError> {
    let bad = |message: String| ValidationError::Data { path: path.to_path_buf(), message };
    let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
    let mut source = Vec::new();
    let mut points = Vec::new();
    let mut header_seen = false;
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if let Some(c) = line.strip_prefix('#') {
            source.push(c.trim().to_string());
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let nums: Option<Vec<f64>> = cells.iter().map(|c| c.parse::<f64>().ok()).collect();
        match nums {
            Some(v) if v.len() >= 2 => points.push((v[0], v[1])),
            _ if !header_seen && points.is_empty() => header_seen = true,
            _ => return Err(bad(format!("line {}: expected two numbers, got `{line}`", n + 1))),
        }
    }
    if points.len() < 2 {
        return Err(bad("fewer than two data points".into()));
    }
    if points.windows(2).any(|w| w[1].0 <= w[0].0) {
        return Err(bad("the first column is not increasing".into()));
    }
    let file = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
    Ok(RefSeries { file, source, points })
}

/// Linear interpolation of `y` at `x` in points sorted by x; `None` outside their range.
pub fn interp(points: &[(f64, f64)], x: f64) -> Option<f64> {
    let first = points.first()?;
    let last = points.last()?;
    if !(first.0..=last.0).contains(&x) {
        return None;
    }
    let k = points.iter().position(|p| p.0 >= x)?;
    if k == 0 {
        return Some(first.1);
    }
    let (a, b) = (points[k - 1], points[k]);
    Some(a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_inside_only() {
        let p = [(0.0, 1.0), (1.0, 3.0), (2.0, 3.0)];
        assert_eq!(interp(&p, 0.5), Some(2.0));
        assert_eq!(interp(&p, 0.0), Some(1.0));
        assert_eq!(interp(&p, 2.0), Some(3.0));
        assert_eq!(interp(&p, 2.1), None);
        assert_eq!(interp(&p, -0.1), None);
    }

    #[test]
    fn reads_the_shipped_series() {
        let s = read_series(&crate::data_path("dam_break_front_koshizuka_oka.csv")).unwrap();
        assert_eq!(s.points.first(), Some(&(0.0, 1.0)));
        assert!(s.source[0].contains("Koshizuka"));
        let m = read_series(&crate::data_path("dam_break_front_martin_moyce_n2_2.csv")).unwrap();
        assert!(m.points.len() >= 10);
    }
}
