//! A clip's labels: the words a user can ask for with `mps plan --style LABEL`
//! (docs/DECISIONS.md, "Control: style and speed").
//!
//! The default rule ([`labels_of`]): split the clip's name (its file stem) on `_`, `-`
//! and digits; drop dataset prefixes (the word `dataset`); lower-case; keep each word
//! once, in order. Then add the clip's [`style_of`] (its manner word, or for names without
//! a word, such as CMU's `02_01`, the subject number) if it is not there yet, so every
//! clip has at least one label and the junction cost's style is always one of them:
//! `dataset-2_walk-turn-left_feminine_001` is {walk, turn, left, feminine}, `02_01` is
//! {02}.
//!
//! `mps extract --labels FILE` overrides the rule per clip with a TSV file
//! ([`parse_labels_tsv`]): one line per clip, `NAME<TAB>label,label,...`; blank lines and
//! lines starting with `#` are skipped. Labels are lower-cased; a label is a non-empty
//! word without whitespace or commas.
//!
//! ```
//! use mps_model::labels::labels_of;
//! assert_eq!(labels_of("dataset-1_walk_normal_001"), ["walk", "normal"]);
//! ```

use crate::style::style_of;

/// The default labels of a clip named `name` (see the module docs).
pub fn labels_of(name: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for word in name.split(|c: char| c == '_' || c == '-' || c.is_ascii_digit()) {
        let w = word.to_lowercase();
        if w.is_empty() || w == "dataset" || out.contains(&w) {
            continue;
        }
        out.push(w);
    }
    let style = style_of(name);
    if !style.is_empty() && !out.contains(&style) {
        out.push(style);
    }
    out
}

/// A labels file line that breaks the format: the 1-based line and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabelsError {
    /// The 1-based line number.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// One line of a labels file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabelsLine {
    /// The 1-based line number.
    pub line: usize,
    /// The clip's name (its file stem).
    pub clip: String,
    /// Its labels, lower-cased, each once.
    pub labels: Vec<String>,
}

/// Parses a labels TSV (see the module docs) into its lines, in file order. Every line is
/// checked: a tab between the name and the labels, a non-empty name given once, at least
/// one label, each a word without whitespace.
pub fn parse_labels_tsv(text: &str) -> Result<Vec<LabelsLine>, LabelsError> {
    let mut out: Vec<LabelsLine> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let err = |message: String| Err(LabelsError { line, message });
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let Some((name, labels)) = raw.split_once('\t') else {
            return err(format!("expected `CLIP<TAB>label,label,...`, found no tab in {trimmed:?}"));
        };
        let name = name.trim();
        if name.is_empty() {
            return err("the clip name before the tab is empty".into());
        }
        if let Some(first) = out.iter().find(|l| l.clip == name) {
            return err(format!("clip {name:?} is labelled twice (first on line {})", first.line));
        }
        let mut words: Vec<String> = Vec::new();
        for label in labels.split(',') {
            let l = label.trim().to_lowercase();
            if l.is_empty() {
                return err(format!("clip {name:?} has an empty label in {:?}", labels.trim()));
            }
            if l.chars().any(char::is_whitespace) {
                return err(format!(
                    "label {l:?} of clip {name:?} contains whitespace (labels are separated by commas)"
                ));
            }
            if !words.contains(&l) {
                words.push(l);
            }
        }
        out.push(LabelsLine { line, clip: name.to_string(), labels: words });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_the_words_of_the_name() {
        assert_eq!(labels_of("dataset-2_walk-turn-left_feminine_001"), ["walk", "turn", "left", "feminine"]);
        assert_eq!(labels_of("dataset-1_walk_normal_001_07"), ["walk", "normal"]);
        assert_eq!(labels_of("walk_Tired"), ["walk", "tired"]);
        // The style keeps its own rule (words split on `_` only), so it may add a label.
        assert_eq!(labels_of("walk_tired2"), ["walk", "tired", "tired2"]);
        assert_eq!(labels_of("02_01"), ["02"]);
        assert_eq!(labels_of("131_02_013"), ["131"]);
    }

    #[test]
    fn the_style_is_always_a_label() {
        for name in ["dataset-1_walk_normal_001", "02_01", "sneak", "walk-back_normal", "x9y"] {
            assert!(labels_of(name).contains(&style_of(name)), "{name}");
        }
    }

    #[test]
    fn a_labels_file_parses_and_names_its_bad_lines() {
        let ok = parse_labels_tsv("# clip\tlabels\n\n02_01\tWalk, tired\n02_03\trun\n").unwrap();
        let lines: Vec<(usize, &str, Vec<&str>)> =
            ok.iter().map(|l| (l.line, l.clip.as_str(), l.labels.iter().map(String::as_str).collect())).collect();
        assert_eq!(lines, [(3, "02_01", vec!["walk", "tired"]), (4, "02_03", vec!["run"])]);
        let line = |t: &str| parse_labels_tsv(t).unwrap_err();
        assert_eq!(line("a\twalk\nb walk\n").line, 2);
        assert!(line("a\twalk\nb walk\n").message.contains("no tab"));
        assert!(line("\twalk\n").message.contains("name before the tab is empty"));
        assert!(line("a\twalk,,run\n").message.contains("empty label"));
        assert!(line("a\t\n").message.contains("empty label"));
        assert!(line("a\tslow walk\n").message.contains("whitespace"));
        let twice = line("a\twalk\n#\na\trun\n");
        assert_eq!((twice.line, twice.message.as_str()), (3, "clip \"a\" is labelled twice (first on line 1)"));
    }
}
