//! Parsers for command-line values: each rejects NaN, infinities and out-of-range numbers
//! with a message naming the problem.

/// A finite number.
pub fn finite(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{s}` is not finite"))
    }
}

/// A finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!("`{s}` must be positive"))
    }
}

/// A finite number >= 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("`{s}` must be 0 or more"))
    }
}

/// The longest time limit, s: 10^6 s (11.6 days). Far beyond any plan, and far inside what
/// `Instant + Duration` holds (a time limit of 10^19 s overflowed it and panicked).
pub const MAX_TIME_LIMIT_S: f64 = 1e6;

/// A time limit: a finite number of seconds > 0 and at most [`MAX_TIME_LIMIT_S`].
pub fn time_limit(s: &str) -> Result<f64, String> {
    let v = positive(s)?;
    if v <= MAX_TIME_LIMIT_S {
        Ok(v)
    } else {
        Err(format!(
            "`{s}` s is more than the {MAX_TIME_LIMIT_S:.0} s (11.6 days) a time limit may be"
        ))
    }
}

/// The most trials or seeds a `bench` or `robustness` run takes: 10^5 (each is a whole plan).
pub const MAX_RUNS: usize = 100_000;

/// A number of trials or seeds: 1 to [`MAX_RUNS`].
pub fn runs(s: &str) -> Result<usize, String> {
    let v = at_least_one(s)?;
    if v <= MAX_RUNS {
        Ok(v)
    } else {
        Err(format!("`{s}` is more than the {MAX_RUNS} runs allowed"))
    }
}

/// A fraction in (0, 1].
pub fn fraction(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v > 0.0 && v <= 1.0 {
        Ok(v)
    } else {
        Err(format!("`{s}` must be a fraction in (0, 1]"))
    }
}

/// An ensemble size: 0 (off) to 64 (each member is a model copy in memory, and each is
/// simulated for every candidate that reaches the ensemble).
pub fn ensemble_size(s: &str) -> Result<usize, String> {
    let v: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number"))?;
    if v <= 64 {
        Ok(v)
    } else {
        Err(format!(
            "`{s}` members is more than the 64 an ensemble may have"
        ))
    }
}

/// An integer >= 1.
pub fn at_least_one(s: &str) -> Result<usize, String> {
    let v: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number"))?;
    if v >= 1 {
        Ok(v)
    } else {
        Err(format!("`{s}` must be at least 1"))
    }
}

/// A point written `X,Z` (a planar scene) or `X,Y,Z` (metres); the scene checks that it
/// has its dimension.
pub fn point(s: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if !(2..=3).contains(&parts.len()) {
        return Err(format!(
            "`{s}` is not X,Z or X,Y,Z (numbers separated by commas)"
        ));
    }
    parts.iter().map(|p| finite(p)).collect()
}

/// A point's coordinates as clap keeps them (one value, not a list of values).
#[derive(Debug, Clone, PartialEq)]
pub struct Coords(pub Vec<f64>);

/// [`point`] for clap.
pub fn coords(s: &str) -> Result<Coords, String> {
    point(s).map(Coords)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_what_it_must() {
        assert_eq!(point("0.5,1"), Ok(vec![0.5, 1.0]));
        assert_eq!(point("1,2,3"), Ok(vec![1.0, 2.0, 3.0]));
        assert!(point("0.5").is_err());
        assert!(point("1,2,3,4").is_err());
        assert!(point("nan,1").is_err());
        assert!(positive("-1").is_err());
        assert!(positive("inf").is_err());
        assert!(positive("0").is_err());
        assert!(at_least_one("0").is_err());
        assert_eq!(at_least_one("2"), Ok(2));
        assert!(fraction("0").is_err() && fraction("1.5").is_err());
        assert_eq!(fraction("0.9"), Ok(0.9));
        assert_eq!(ensemble_size("0"), Ok(0));
        assert!(ensemble_size("65").is_err() && ensemble_size("-1").is_err());
        assert!(time_limit("1e19").is_err() && time_limit("1e308").is_err());
        assert!(time_limit("nan").is_err() && time_limit("-0").is_err());
        assert_eq!(time_limit("1000000"), Ok(1e6));
        assert!(runs("100001").is_err() && runs("0").is_err());
    }
}
