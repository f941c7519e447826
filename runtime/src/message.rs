//! The messages of problems in a user's files (packings, scenes): one line each, whatever the
//! text they quote.

/// `text` on one line: the control characters of the user's text that a message quotes (a TOML
/// string's `\n` or `\t`, say) shown escaped, so that one problem stays one line.
pub fn one_line(text: impl Into<String>) -> String {
    let text = text.into();
    if !text.chars().any(char::is_control) {
        return text;
    }
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().collect()
            } else {
                c.to_string()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_the_rest_kept() {
        assert_eq!(one_line("a1 + √b"), "a1 + √b");
        assert_eq!(
            one_line("cannot parse `\n1e-3(\t`\r"),
            "cannot parse `\\n1e-3(\\t`\\r"
        );
        assert_eq!(one_line("bell \u{7}"), "bell \\u{7}");
        assert_eq!(one_line("x\ny").lines().count(), 1);
    }
}
