//! Messages for what the TOML parser rejects: which table an error lies in, serde's wording made plain, and
//! "did you mean ...?" with the valid name nearest to a misspelt field or node name.

/// The table a byte offset lies in, for parser errors that do not say: `shaft #2` for the second
/// `[[shaft]]`, `[analysis]` for a plain table, empty at the top level.
pub(crate) fn enclosing_table(text: &str, offset: usize) -> String {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let mut header: Option<&str> = None;
    for line in before.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            header = Some(t.split('#').next().unwrap_or(t).trim());
        }
    }
    let Some(h) = header else {
        return String::new();
    };
    if let Some(kind) = h.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
        let kind = kind.trim();
        // The element by its name where the table gives one (`shaft 'nose'`), else by its number.
        let start = before.rfind(h).unwrap_or(0);
        let end = text[offset..].find("\n[").map_or(text.len(), |i| offset + i);
        if let Some(name) = table_name(&text[start..end]) {
            return format!("{kind} '{name}'");
        }
        let count = before.lines().filter(|l| l.trim().split('#').next().unwrap_or("").trim() == h).count();
        format!("{kind} #{count}")
    } else {
        h.to_string()
    }
}

/// The `name = "..."` of a table's text (its header line first), if it has one on a line of its own.
fn table_name(table: &str) -> Option<&str> {
    table.lines().skip(1).find_map(|l| {
        let (key, value) = l.split_once('=')?;
        if key.trim() != "name" {
            return None;
        }
        let v = value.trim();
        let v = v.strip_prefix('"')?;
        Some(&v[..v.find('"')?])
    })
}

/// `text` with the lines that `span` touches replaced by spaces (newlines kept, so every other offset
/// stays), or `None` when they are blank already.
pub(crate) fn blank_lines(text: &str, span: std::ops::Range<usize>) -> Option<String> {
    let start = text[..span.start.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
    let end = text[span.end.min(text.len())..].find('\n').map_or(text.len(), |i| span.end + i);
    if text[start..end].trim().is_empty() {
        return None;
    }
    let mut out = String::with_capacity(text.len());
    out.push_str(&text[..start]);
    out.extend(text[start..end].chars().map(|c| if c == '\n' { '\n' } else { ' ' }));
    out.push_str(&text[end..]);
    Some(out)
}

/// The parser's message, with serde's note on the untagged value enums (which names internal types and not
/// what was expected) replaced by what may be written there.
pub(crate) fn toml_message(message: &str) -> String {
    let message = message.trim();
    if let Some(suggestion) = unknown_field(message) {
        return format!("{message}; did you mean `{suggestion}`?");
    }
    if message.contains("untagged enum RawValue") {
        "expected a number (in SI units) or a string with a unit, e.g. \"50 mm\"".to_string()
    } else if message.contains("untagged enum RawOrders") {
        "expected a list of numbers, e.g. [1, 2, 4.5], or a string \"start:stop:step\" or \"1,2,4.5\"".to_string()
    } else {
        message.to_string()
    }
}

/// For serde's "unknown field `x`, expected one of `a`, `b`, ..." the expected name nearest to `x`, when it is
/// near enough to be a typo.
pub(crate) fn unknown_field(message: &str) -> Option<&str> {
    let rest = message.strip_prefix("unknown field `")?;
    let (field, expected) = rest.split_once('`')?;
    let names = expected.split('`').skip(1).step_by(2);
    nearest(field, names)
}

/// The candidate nearest to `word` in edit distance, if within a third of its length (at least 1, at most 3):
/// a typo, not another word.
pub(crate) fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).clamp(1, 3);
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// Edit distance over characters, a swap of two neighbours counting as one edit (optimal string alignment:
/// `titel` is one edit from `title`); O(len a x len b), for names only.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for j in 0..=b.len() {
        d[0][j] = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (d[i - 1][j] + 1).min(d[i][j - 1] + 1).min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = best;
        }
    }
    d[a.len()][b.len()]
}
