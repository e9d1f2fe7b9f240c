//! A clip's style, from its file name (docs/DECISIONS.md, "Transition costs").
//!
//! The rule: split the clip's name (the file stem) on `_`; drop the tokens that are all
//! digits (take numbers, subject numbers, copy numbers) and dataset prefixes
//! (`dataset`, `dataset-2`, …: a word followed by `-` and digits, or the word `dataset`
//! alone). Of the words left, the style is the **last** one, since motion-capture names
//! put the action first and the manner last (`walk-turn-left_feminine` is feminine,
//! `walk_normal` normal). A name with no word left (CMU's `SUBJECT_TAKE`, e.g. `02_01`)
//! takes its first numeric token, the subject: one performer's takes form one style. A
//! name with no token at all is its own style.

/// The style of a clip named `name` (see the module docs).
pub fn style_of(name: &str) -> String {
    let tokens: Vec<&str> = name.split('_').filter(|t| !t.is_empty()).collect();
    let numeric = |t: &str| t.chars().all(|c| c.is_ascii_digit());
    let prefix = |t: &str| {
        let lower = t.to_ascii_lowercase();
        lower == "dataset" || lower.strip_prefix("dataset-").is_some_and(|n| !n.is_empty() && numeric(n))
    };
    let words: Vec<&str> = tokens.iter().copied().filter(|t| !numeric(t) && !prefix(t)).collect();
    if let Some(last) = words.last() {
        return last.to_ascii_lowercase();
    }
    match tokens.iter().find(|t| numeric(t)) {
        Some(subject) => subject.to_string(),
        None => name.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::style_of;

    /// Asserts that each (clip name, style) pair holds.
    fn styles(cases: &[(&str, &str)]) {
        for &(name, style) in cases {
            assert_eq!(style_of(name), style, "{name:?}");
        }
    }

    #[test]
    fn the_manner_word_is_the_style() {
        styles(&[
            ("dataset-1_walk_normal_001", "normal"),
            ("dataset-2_walk-turn-left_feminine_001", "feminine"),
            ("dataset-1_walk_normal_001_07", "normal"),
            ("dataset-1_run_happy_001", "happy"),
            ("walk_Tired", "tired"),
            ("sneak", "sneak"),
        ]);
    }

    #[test]
    fn subject_numbers_stand_in_for_styles() {
        styles(&[("02_01", "02"), ("131_02_013", "131"), ("dataset-1", "dataset-1"), ("", "")]);
    }
}
