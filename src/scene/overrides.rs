//! Changes to a scene's text before it is read: `--set KEY=VALUE` on the command line, and the
//! variants of `packice study`. Working on the TOML text keeps every check of the scene reader
//! (types, ranges, unknown keys, the rules across keys) for the changed scene too.

/// Sets the dotted `key` of the TOML document `source` to `value` (creating tables on the
/// way), and returns the new document. The rest of the text is left as it was written, so that
/// an error in the changed scene names the line of the user's own file.
pub fn set_key(source: &str, key: &str, value: toml::Value) -> Result<String, String> {
    let mut doc: toml_edit::DocumentMut = source
        .parse()
        .map_err(|e| format!("the scene is not valid TOML: {e}"))?;
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().ok_or("an empty key")?;
    if last.is_empty() || parts.iter().any(|p| p.is_empty()) {
        return Err(format!("`{key}` is not a dotted key"));
    }
    let not_a_table = |part: &str| format!("`{part}` in `{key}` is not a table in the scene");
    let mut item = doc.as_item_mut();
    for part in &parts {
        // Within an inline table a new level is an inline table too (a standard one there
        // would not be written).
        let inline = item.is_inline_table();
        let table = item.as_table_like_mut().ok_or_else(|| not_a_table(part))?;
        if !table.contains_key(part) {
            let level = if inline {
                toml_edit::Item::Value(toml_edit::InlineTable::new().into())
            } else {
                toml_edit::table()
            };
            table.insert(part, level);
        }
        item = table.get_mut(part).ok_or_else(|| not_a_table(part))?;
    }
    let table = item
        .as_table_like_mut()
        .ok_or_else(|| not_a_table(parts.last().copied().unwrap_or(key)))?;
    let new = edit_value(&value)?;
    match table.get_mut(last) {
        // Where the key was, keeping its comment.
        Some(toml_edit::Item::Value(old)) => {
            let decor = old.decor().clone();
            *old = new;
            *old.decor_mut() = decor;
        }
        _ => {
            table.insert(last, toml_edit::Item::Value(new));
        }
    }
    let text = doc.to_string();
    // The scene as it will be read holds the value at the key.
    let read: toml::Table = text
        .parse()
        .map_err(|e| format!("the changed scene is not valid TOML: {e}"))?;
    let mut at = Some(&read);
    for part in &parts {
        at = at
            .and_then(|t| t.get(*part))
            .and_then(toml::Value::as_table);
    }
    match at.and_then(|t| t.get(last)) {
        Some(got) if got.to_string() == value.to_string() => Ok(text),
        _ => Err(format!("`{key}` could not be set in the scene")),
    }
}

/// `value` as an editable TOML value (a table as an inline one).
fn edit_value(value: &toml::Value) -> Result<toml_edit::Value, String> {
    let mut wrapper = toml::Table::new();
    wrapper.insert("v".to_owned(), value.clone());
    let text = toml::to_string(&wrapper).map_err(|e| format!("writing the value: {e}"))?;
    let mut doc: toml_edit::DocumentMut = text
        .parse()
        .map_err(|e| format!("reading the value back: {e}"))?;
    doc.remove("v")
        .and_then(|item| item.into_value().ok())
        .ok_or_else(|| "the value is not a TOML value".to_owned())
}

/// Splits `KEY=VALUE` and reads VALUE as a TOML value (`9e9`, `true`, `[1.0, 2.0]`,
/// `{ type = "linear", ... }`), or as a string when it is not one (`composite`).
pub fn parse_assignment(text: &str) -> Result<(String, toml::Value), String> {
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}` is not KEY=VALUE (e.g. ice.thickness_m=0.01)"))?;
    let (key, value) = (key.trim(), value.trim());
    if key.is_empty() {
        return Err(format!("`{text}` has no key before `=`"));
    }
    let parsed = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"));
    Ok((
        key.to_owned(),
        parsed.unwrap_or_else(|| toml::Value::String(value.to_owned())),
    ))
}

/// Applies every `KEY=VALUE` of `assignments` to `source` in order.
pub fn apply(source: &str, assignments: &[String]) -> Result<String, String> {
    let mut text = source.to_owned();
    for a in assignments {
        let (key, value) = parse_assignment(a)?;
        text = set_key(&text, &key, value).map_err(|e| format!("--set {a}: {e}"))?;
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_is_set_in_the_scene_text() {
        let text = "[time]\ndt_safety_factor = 0.2\n[ice.field]\nlength_m = 6.0\n";
        let out = set_key(text, "time.dt_safety_factor", toml::Value::Float(0.1)).unwrap();
        let t: toml::Table = out.parse().unwrap();
        assert_eq!(t["time"]["dt_safety_factor"].as_float(), Some(0.1));
        let out = set_key(text, "ice.field.length_m", toml::Value::Float(9.0)).unwrap();
        let t: toml::Table = out.parse().unwrap();
        assert_eq!(t["ice"]["field"]["length_m"].as_float(), Some(9.0));
        assert!(set_key(text, "time.dt_safety_factor.x", toml::Value::Float(1.0)).is_err());
        assert!(set_key(text, "time..x", toml::Value::Float(1.0)).is_err());
    }

    #[test]
    fn the_rest_of_the_scene_keeps_its_lines_and_comments() {
        let text = "# my scene\n[time]\ndt_safety_factor = 0.2   # the paper's\n\n[ice]\nthickness_m = 0.02\n";
        let out = set_key(text, "time.dt_safety_factor", toml::Value::Float(0.1)).unwrap();
        assert_eq!(
            out,
            "# my scene\n[time]\ndt_safety_factor = 0.1   # the paper's\n\n[ice]\nthickness_m = 0.02\n"
        );
        // A table value goes in inline; a new key is added to its table.
        let mut model = toml::Table::new();
        model.insert("type".into(), toml::Value::String("linear".into()));
        let out = set_key(text, "ice.stiffness", toml::Value::Table(model)).unwrap();
        let t: toml::Table = out.parse().unwrap();
        assert_eq!(t["ice"]["stiffness"]["type"].as_str(), Some("linear"));
        assert!(out.starts_with("# my scene\n[time]\ndt_safety_factor = 0.2"));
        // A new level inside an inline table.
        let text = "[contact]\nmodel = { type = \"hertz_mindlin\" }\n";
        let out = set_key(text, "contact.model.extra.depth", toml::Value::Integer(3)).unwrap();
        let t: toml::Table = out.parse().unwrap();
        assert_eq!(
            t["contact"]["model"]["extra"]["depth"].as_integer(),
            Some(3)
        );
        assert_eq!(
            t["contact"]["model"]["type"].as_str(),
            Some("hertz_mindlin")
        );
        // TOML 1.1, as the scene reader takes it: a trailing comma in an inline table.
        let text = "[contact]\nmodel = { type = \"linear\", }\n";
        assert!(set_key(text, "contact.model.type", toml::Value::String("x".into())).is_ok());
    }

    #[test]
    fn values_are_read_as_toml_or_else_as_strings() {
        let (k, v) = parse_assignment("ice.youngs_modulus_pa=9e9").unwrap();
        assert_eq!(
            (k.as_str(), v.as_float()),
            ("ice.youngs_modulus_pa", Some(9e9))
        );
        let (_, v) = parse_assignment("ship.speeds_mps = [3.0]").unwrap();
        assert_eq!(v.as_array().map(|a| a.len()), Some(1));
        let (_, v) = parse_assignment("ice.floe_model=composite").unwrap();
        assert_eq!(v.as_str(), Some("composite"));
        let (_, v) = parse_assignment("time.coasting=false").unwrap();
        assert_eq!(v.as_bool(), Some(false));
        assert!(parse_assignment("ice.thickness_m").is_err());
        assert!(parse_assignment("=3").is_err());
    }

    #[test]
    fn assignments_apply_in_order() {
        let text = "[ice]\nthickness_m = 0.02\n";
        let out = apply(
            text,
            &[
                "ice.thickness_m=0.01".into(),
                "ice.thickness_m=0.005".into(),
            ],
        )
        .unwrap();
        let t: toml::Table = out.parse().unwrap();
        assert_eq!(t["ice"]["thickness_m"].as_float(), Some(0.005));
    }
}
