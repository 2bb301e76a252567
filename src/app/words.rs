//! Counts in words for what the commands print: `1 rollout`, `2 rollouts`.

/// `n` and `what`, plural unless `n` is 1 (`what` + "s", or "es" after ch, sh, s, x):
/// `count(1, "thread")` is `1 thread`, `count(3, "batch")` is `3 batches`.
pub fn count(n: usize, what: &str) -> String {
    if n == 1 {
        return format!("1 {what}");
    }
    let es = ["ch", "sh", "s", "x"].iter().any(|e| what.ends_with(e));
    format!("{n} {what}{}", if es { "es" } else { "s" })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_is_singular_and_every_other_count_plural() {
        assert_eq!(count(1, "rollout"), "1 rollout");
        assert_eq!(count(0, "rollout"), "0 rollouts");
        assert_eq!(
            count(2, "whole-plan simulation"),
            "2 whole-plan simulations"
        );
        assert_eq!(count(4, "batch"), "4 batches");
    }
}
