//! Splitting a `--set` path into keys.

/// Splits `a.b[2].c` into `["a", "b", "2", "c"]`.
pub(super) fn split_path(path: &str) -> Result<Vec<String>, String> {
    if path.is_empty() {
        return Err("empty path before `=`".to_string());
    }
    let mut keys = Vec::new();
    for part in path.split('.') {
        let mut rest = part;
        // `name[i][j]` → name, i, j
        let head_end = rest.find('[').unwrap_or(rest.len());
        let head = &rest[..head_end];
        if !head.is_empty() {
            keys.push(head.to_string());
        }
        rest = &rest[head_end..];
        while let Some(stripped) = rest.strip_prefix('[') {
            let Some(close) = stripped.find(']') else {
                return Err(format!("unclosed `[` in path `{path}`"));
            };
            let idx = stripped[..close].trim();
            if idx.is_empty() {
                return Err(format!("empty `[]` in path `{path}`"));
            }
            keys.push(idx.to_string());
            rest = &stripped[close + 1..];
        }
        if !rest.is_empty() {
            return Err(format!("unexpected `{rest}` in path `{path}`"));
        }
        if part.is_empty() {
            return Err(format!("empty component in path `{path}`"));
        }
    }
    Ok(keys)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_paths() {
        assert_eq!(split_path("a.b.c").unwrap(), ["a", "b", "c"]);
        assert_eq!(split_path("bodies[1].shape").unwrap(), ["bodies", "1", "shape"]);
        assert_eq!(split_path("x[1][2]").unwrap(), ["x", "1", "2"]);
        assert!(split_path("a..b").is_err());
        assert!(split_path("").is_err());
        assert!(split_path("a[1").is_err());
        assert!(split_path("a[1]b").is_err());
    }

    #[test]
    fn split_path_errors_name_the_path() {
        assert_eq!(split_path("").unwrap_err(), "empty path before `=`");
        assert_eq!(split_path("a[1").unwrap_err(), "unclosed `[` in path `a[1`");
        assert_eq!(split_path("a[]").unwrap_err(), "empty `[]` in path `a[]`");
        assert_eq!(split_path("a[1]b").unwrap_err(), "unexpected `b` in path `a[1]b`");
        assert_eq!(split_path("a..b").unwrap_err(), "empty component in path `a..b`");
    }
}
