//! Finds where a dotted key (`ice.classes[2].probability`) stands in a scene's TOML text, so
//! that rules checked after reading can still point at a line.

use toml::de::{DeTable, DeValue};

/// Byte range of the value at `key`, or of the closest enclosing value that exists.
pub(super) fn span_of(source: &str, key: &str) -> Option<std::ops::Range<usize>> {
    let root = DeTable::parse(source).ok()?;
    let mut span = root.span();
    let mut table = root.get_ref();
    let mut current: Option<&DeValue<'_>> = None;
    for segment in segments(key) {
        let next = match (segment, current) {
            (Segment::Key(k), None) => table.get(k),
            (Segment::Key(k), Some(DeValue::Table(t))) => {
                table = t;
                t.get(k)
            }
            (Segment::Index(i), Some(DeValue::Array(a))) => a.get(i),
            _ => None,
        };
        let Some(next) = next else { break };
        span = next.span();
        current = Some(next.get_ref());
        if let DeValue::Table(t) = next.get_ref() {
            table = t;
        }
    }
    Some(span)
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

fn segments(key: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in key.split('.').filter(|p| !p.is_empty()) {
        let (name, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            out.push(Segment::Key(name));
        }
        for index in rest.split(['[', ']']).filter(|s| !s.is_empty()) {
            if let Ok(i) = index.parse() {
                out.push(Segment::Index(i));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_array_entries() {
        let src = "a = 1\n[b]\nc = 2\n[[b.d]]\ne = 3\n[[b.d]]\ne = 4\n";
        let span = span_of(src, "b.d[1].e").unwrap();
        assert_eq!(&src[span], "4");
        let span = span_of(src, "b.c").unwrap();
        assert_eq!(&src[span], "2");
    }
}
