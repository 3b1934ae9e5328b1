//! Fingerspelling in requests: ASL gloss tokens that spell a word with the manual alphabet.
//!
//! A request names signs by name or gloss (`father`, `FATHER`, `THANK-YOU`: the sign library
//! resolves words), or spells a word in either of the two ways ASL glosses write it:
//! single capital letters joined by dashes (`J-O-H-N`), or `fs-` followed by the letters
//! (`fs-JOHN`). Each letter is the sign `fs-<letter>` of the alphabet in `policies/` (see
//! `scripts/fingerspelling`); a lowercase `fs-j` names that letter's sign itself, played like
//! any other sign. One capital letter alone is spelled (`A`). A token of one-character parts
//! joined by dashes is read as spelling, so a malformed one (`J-3`) is an error rather than
//! an unknown sign.

/// One token of a request.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Token {
    /// A sign by name.
    Sign(String),
    /// A word to spell, as the names of its letters' signs (`fs-j`, `fs-o`, ...).
    Spell(Vec<String>),
}

/// The sign name of a letter: `fs-` and the letter in lowercase.
pub fn letter_sign(letter: char) -> String {
    format!("fs-{}", letter.to_ascii_lowercase())
}

/// Reads one request token; the error says what is wrong with it.
pub fn parse(token: &str) -> Result<Token, String> {
    if let Some(rest) = token.strip_prefix("fs-") {
        if rest.is_empty() {
            return Err(
                "nothing to spell after `fs-` (write the word in capitals, e.g. fs-JOHN)".into(),
            );
        }
        if let Some(c) = rest.chars().find(|c| !c.is_ascii_alphabetic()) {
            return Err(format!(
                "`{c}` cannot be fingerspelled; after `fs-` give letters A–Z only, e.g. fs-JOHN"
            ));
        }
        if rest.len() == 1 && rest.bytes().all(|b| b.is_ascii_lowercase()) {
            return Ok(Token::Sign(token.to_owned()));
        }
        return Ok(Token::Spell(rest.chars().map(letter_sign).collect()));
    }
    if !token.bytes().any(|b| b.is_ascii_uppercase()) {
        return Ok(Token::Sign(token.to_owned()));
    }
    // A gloss (HELLO, THANK-YOU): a word, not single letters.
    let spelled = token.len() == 1 || token.split('-').all(|p| p.chars().count() <= 1);
    if !spelled {
        return Ok(Token::Sign(token.to_owned()));
    }
    // Capital letters joined by single dashes.
    let mut letters = Vec::new();
    for (i, part) in token.split('-').enumerate() {
        let mut chars = part.chars();
        match (chars.next(), chars.next()) {
            (None, _) => {
                return Err(format!(
                    "empty letter at position {} (fingerspelling is capital letters joined \
                     by single dashes, e.g. J-O-H-N)",
                    i + 1
                ))
            }
            (Some(c), None) if c.is_ascii_uppercase() => letters.push(letter_sign(c)),
            (Some(c), None) => {
                return Err(format!(
                    "`{c}` at position {} is not a capital letter A–Z",
                    i + 1
                ))
            }
            (Some(_), Some(_)) => {
                return Err(format!(
                    "`{part}` is not one letter (fingerspelling is capital letters joined by \
                     single dashes, e.g. J-O-H-N, or fs-JOHN); sign names are lowercase"
                ))
            }
        }
    }
    Ok(Token::Spell(letters))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spell(letters: &str) -> Token {
        Token::Spell(letters.chars().map(letter_sign).collect())
    }

    #[test]
    fn both_gloss_forms_spell_and_names_stay_names() {
        assert_eq!(parse("J-O-H-N").unwrap(), spell("john"));
        assert_eq!(parse("fs-JOHN").unwrap(), spell("john"));
        assert_eq!(parse("fs-john").unwrap(), spell("john"));
        assert_eq!(parse("A").unwrap(), spell("a"));
        assert_eq!(parse("father").unwrap(), Token::Sign("father".into()));
        assert_eq!(parse("fs-j").unwrap(), Token::Sign("fs-j".into()));
        assert_eq!(parse("fs-J").unwrap(), spell("j"));
        // Glosses are words for the library to resolve.
        assert_eq!(parse("HELLO").unwrap(), Token::Sign("HELLO".into()));
        assert_eq!(parse("THANK-YOU").unwrap(), Token::Sign("THANK-YOU".into()));
        // Not ours to judge: the sign library refuses bad names.
        assert_eq!(parse("../etc").unwrap(), Token::Sign("../etc".into()));
    }

    #[test]
    fn malformed_spellings_say_what_is_wrong() {
        for (token, says) in [
            ("J--N", "empty letter at position 2"),
            ("J-O-", "empty letter at position 3"),
            ("-J", "empty letter at position 1"),
            ("fs-", "nothing to spell after `fs-`"),
            ("fs-J-O", "`-` cannot be fingerspelled"),
            ("fs-J0HN", "`0` cannot be fingerspelled"),
            ("J-3", "`3` at position 2 is not a capital letter"),
            ("J-o", "`o` at position 2 is not a capital letter"),
        ] {
            let e = parse(token).unwrap_err();
            assert!(e.contains(says), "{token}: {e}");
        }
    }
}
