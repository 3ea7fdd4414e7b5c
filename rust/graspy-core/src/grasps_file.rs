//! The grasps file's validation: what `graspy score` (and every reader of a grasps document)
//! accepts, checked while walking the parsed document once, in parallel over its grasps.
//!
//! The format is documented by `python/graspy/schemas/grasps.schema.json` (JSON Schema 2020-12);
//! this walk accepts exactly the documents that schema accepts, plus the checks a schema cannot
//! state (a normal per contact, no zero normal, a pose that is a rigid transform). The Python
//! tests hold the two together on a corpus of valid and invalid documents
//! (`tests/test_grasps_validation.py`). Unknown keys are allowed everywhere and left alone: the
//! caller keeps the document it parsed and passes them through.
//!
//! The error reported is the first: a top-level key's before any grasp's, then the grasp with
//! the lowest index, and in it the shallowest problem (a grasp that is not an object, before one
//! of its contacts with two numbers). jsonschema orders its errors by path length first, then by
//! path text (`grasps[10]` before `grasps[9]`); the grasp's index is the more useful order.

use rayon::prelude::*;
use serde_json::Value;

/// Where a grasps document breaks the format, and how.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FormatError {
    /// `grasps[3].contacts[0]`, `schema_version` or `(top level)`; empty when the text is not
    /// JSON (the parser's message says where).
    pub location: String,
    pub message: String,
}

impl std::fmt::Display for FormatError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.location.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.location, self.message)
        }
    }
}

/// What the text holds: a whole document (`{"grasps": [...], ...}`), a JSON array of grasps
/// (a batch of JSON Lines), or one grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    Document,
    Grasps,
    Grasp,
}

/// Parses `text` and checks it against the format; `first_index` is the index in the whole
/// file of the text's first grasp (a batch of JSON Lines), for the messages.
pub fn validate_text(text: &str, shape: Shape, first_index: usize) -> Result<(), FormatError> {
    let value: Value =
        serde_json::from_str(text).map_err(|e| FormatError { location: String::new(), message: format!("not valid JSON: {e}") })?;
    match shape {
        Shape::Document => validate_document(&value, first_index),
        Shape::Grasps => match &value {
            Value::Array(grasps) => validate_grasps(grasps, first_index),
            other => {
                Err(FormatError { location: "(top level)".into(), message: format!("expected a list of grasps, got {}", kind(other)) })
            }
        },
        Shape::Grasp => validate_grasp(&value, first_index).map_err(|(location, message)| FormatError { location, message }),
    }
}

/// A whole grasps document (module docs).
pub fn validate_document(value: &Value, first_index: usize) -> Result<(), FormatError> {
    let top = |key: &str, message: String| FormatError { location: key.to_string(), message };
    let Value::Object(doc) = value else {
        return Err(top("(top level)", format!("expected an object, got {}", kind(value))));
    };
    let Some(grasps) = doc.get("grasps") else {
        return Err(top("(top level)", "'grasps' is required".into()));
    };
    if let Some(v) = doc.get("schema") {
        constant(v, "graspy.grasps").map_err(|m| top("schema", m))?;
    }
    if let Some(v) = doc.get("schema_version") {
        match v.as_f64() {
            Some(x) if x == 1.0 || x == 2.0 => {}
            _ => return Err(top("schema_version", format!("must be 1 or 2, got {}", shown(v)))),
        }
    }
    if let Some(v) = doc.get("units") {
        constant(v, "m").map_err(|m| top("units", m))?;
    }
    if let Some(v) = doc.get("frame") {
        constant(v, "object").map_err(|m| top("frame", m))?;
    }
    if let Some(v) = doc.get("object") {
        validate_object(v).map_err(|(key, m)| top(&key, m))?;
    }
    if let Some(v) = doc.get("gripper") {
        if !v.is_string() {
            return Err(top("gripper", format!("expected a string, got {}", kind(v))));
        }
    }
    match grasps {
        Value::Array(list) => validate_grasps(list, first_index),
        other => Err(top("grasps", format!("expected a list of grasps, got {}", kind(other)))),
    }
}

/// Every grasp of a list, in parallel; the lowest index's error.
pub fn validate_grasps(grasps: &[Value], first_index: usize) -> Result<(), FormatError> {
    // The first failing grasp in order; later ones are not looked at once it is found (a
    // 20 MB list of numbers is 10 million errors otherwise).
    match grasps.par_iter().enumerate().find_map_first(|(i, g)| validate_grasp(g, first_index + i).err()) {
        Some((location, message)) => Err(FormatError { location, message }),
        None => Ok(()),
    }
}

type Problem = (String, String);

fn validate_object(v: &Value) -> Result<(), Problem> {
    let at = |key: &str| format!("object.{key}");
    let Value::Object(o) = v else {
        return Err(("object".into(), format!("expected an object, got {}", kind(v))));
    };
    if let Some(m) = o.get("mesh") {
        if !m.is_string() {
            return Err((at("mesh"), format!("expected a string, got {}", kind(m))));
        }
    }
    if let Some(u) = o.get("units") {
        if !matches!(u.as_str(), Some("m" | "cm" | "mm")) {
            return Err((at("units"), format!("must be 'm', 'cm' or 'mm', got {}", shown(u))));
        }
    }
    if let Some(c) = o.get("center_of_mass") {
        vector3(c).map_err(|m| (at("center_of_mass"), m))?;
    }
    for key in ["torque_radius", "scale"] {
        if let Some(x) = o.get(key) {
            match number(x) {
                Some(x) if x > 0.0 => {}
                Some(x) => return Err((at(key), format!("must be > 0, got {x}"))),
                None => return Err((at(key), format!("expected a number, got {}", kind(x)))),
            }
        }
    }
    Ok(())
}

/// One grasp: the schema's rules, then the checks it cannot state.
fn validate_grasp(g: &Value, index: usize) -> Result<(), Problem> {
    let here = format!("grasps[{index}]");
    let Value::Object(g) = g else {
        return Err((here, format!("expected a grasp object, got {}", kind(g))));
    };
    if !["contacts", "pose", "T_object_gripper"].iter().any(|k| g.contains_key(*k)) {
        return Err((here, "a grasp needs 'contacts', 'pose' or 'T_object_gripper'".into()));
    }
    let at = |key: &str| format!("{here}.{key}");
    let contacts = match g.get("contacts") {
        Some(c) => {
            let n = vectors(c).map_err(|(sub, m)| (format!("{}{sub}", at("contacts")), m))?;
            if n == 0 {
                return Err((at("contacts"), "needs at least one contact".into()));
            }
            Some(n)
        }
        None => None,
    };
    for key in ["normals", "tangents"] {
        if let Some(v) = g.get(key) {
            let n = vectors(v).map_err(|(sub, m)| (format!("{}{sub}", at(key)), m))?;
            if let Some(c) = contacts {
                if n != c {
                    return Err((at(key), format!("{n} entries for {c} contacts")));
                }
            }
        }
    }
    if let Some(mu) = g.get("mu") {
        match mu {
            Value::Array(values) => {
                for (j, x) in values.iter().enumerate() {
                    non_negative(x).map_err(|m| (format!("{}[{j}]", at("mu")), m))?;
                }
                if let Some(c) = contacts {
                    if values.len() != c {
                        return Err((at("mu"), format!("{} values for {c} contacts", values.len())));
                    }
                }
            }
            x => non_negative(x).map_err(|m| (at("mu"), format!("{m} (or a list, one per contact)")))?,
        }
    }
    for key in ["pose", "T_object_gripper"] {
        if let Some(p) = g.get(key) {
            pose(p).map_err(|(sub, m)| (format!("{}{sub}", at(key)), m))?;
        }
    }
    for key in ["width", "opening", "contact_span"] {
        if let Some(x) = g.get(key) {
            non_negative(x).map_err(|m| (at(key), m))?;
        }
    }
    for key in ["labels", "scores"] {
        if let Some(x) = g.get(key) {
            if !x.is_object() {
                return Err((at(key), format!("expected an object, got {}", kind(x))));
            }
        }
    }
    if let Some(x) = g.get("pads") {
        if !x.is_array() {
            return Err((at("pads"), format!("expected a list, got {}", kind(x))));
        }
    }
    // The checks a schema cannot state.
    if let Some(Value::Array(normals)) = g.get("normals") {
        for (j, n) in normals.iter().enumerate() {
            let v = as_vector3(n);
            if v.iter().all(|x| *x == 0.0) {
                return Err((format!("{}[{j}]", at("normals")), "a normal cannot be zero".into()));
            }
        }
    }
    // `pose` wins over `T_object_gripper` when both are there, as the readers take it.
    if let Some((key, p)) = g.get("pose").map(|p| ("pose", p)).or_else(|| g.get("T_object_gripper").map(|p| ("T_object_gripper", p))) {
        rigid(p).map_err(|m| (at(key), m))?;
    }
    Ok(())
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    }
}

/// A value as a message quotes it: strings and numbers as they are, anything else by its kind.
fn shown(v: &Value) -> String {
    match v {
        Value::String(s) => {
            let mut text: String = s.chars().take(40).collect();
            if s.chars().count() > 40 {
                text.push_str("...");
            }
            format!("'{}'", text.escape_debug())
        }
        Value::Number(n) => n.to_string(),
        other => kind(other).into(),
    }
}

fn constant(v: &Value, expected: &str) -> Result<(), String> {
    if v.as_str() == Some(expected) {
        Ok(())
    } else {
        Err(format!("must be '{expected}', got {}", shown(v)))
    }
}

fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Number(n) => n.as_f64(),
        _ => None,
    }
}

fn non_negative(v: &Value) -> Result<(), String> {
    match number(v) {
        Some(x) if x >= 0.0 => Ok(()),
        Some(x) => Err(format!("must be >= 0, got {x}")),
        None => Err(format!("expected a number, got {}", kind(v))),
    }
}

fn vector3(v: &Value) -> Result<(), String> {
    let Value::Array(items) = v else {
        return Err(format!("expected 3 numbers, got {}", kind(v)));
    };
    if items.len() != 3 {
        return Err(format!("expected 3 numbers, got {}", items.len()));
    }
    match items.iter().find(|x| number(x).is_none()) {
        Some(bad) => Err(format!("expected 3 numbers, got {} among them", kind(bad))),
        None => Ok(()),
    }
}

/// A list of 3-vectors: its length, or the first bad entry's `[j]` and what is wrong.
fn vectors(v: &Value) -> Result<usize, Problem> {
    let Value::Array(items) = v else {
        return Err((String::new(), format!("expected a list of 3-vectors, got {}", kind(v))));
    };
    for (j, item) in items.iter().enumerate() {
        vector3(item).map_err(|m| (format!("[{j}]"), m))?;
    }
    Ok(items.len())
}

fn as_vector3(v: &Value) -> [f64; 3] {
    let mut out = [0.0; 3];
    if let Value::Array(items) = v {
        for (o, x) in out.iter_mut().zip(items) {
            *o = number(x).unwrap_or(0.0);
        }
    }
    out
}

/// A 4x4 matrix of numbers.
fn pose(v: &Value) -> Result<(), Problem> {
    let Value::Array(rows) = v else {
        return Err((String::new(), format!("expected 4 rows of 4 numbers, got {}", kind(v))));
    };
    if rows.len() != 4 {
        return Err((String::new(), format!("expected 4 rows of 4 numbers, got {} rows", rows.len())));
    }
    for (i, row) in rows.iter().enumerate() {
        let bad = match row {
            Value::Array(xs) if xs.len() == 4 => {
                xs.iter().find(|x| number(x).is_none()).map(|x| format!("expected 4 numbers, got {} among them", kind(x)))
            }
            Value::Array(xs) => Some(format!("expected 4 numbers, got {}", xs.len())),
            other => Some(format!("expected 4 numbers, got {}", kind(other))),
        };
        if let Some(message) = bad {
            return Err((format!("[{i}]"), message));
        }
    }
    Ok(())
}

/// A checked 4x4 matrix is a rigid transform's: an orthonormal rotation part (to 1e-6) and a
/// last row 0 0 0 1. A reflection passes here and is refused by the closing model, which says so.
fn rigid(v: &Value) -> Result<(), String> {
    let m: Vec<Vec<f64>> = match v {
        Value::Array(rows) => rows
            .iter()
            .map(|r| r.as_array().map(|xs| xs.iter().map(|x| number(x).unwrap_or(f64::NAN)).collect()).unwrap_or_default())
            .collect(),
        _ => return Ok(()),
    };
    for a in 0..3 {
        for b in 0..3 {
            let d: f64 = (0..3).map(|k| m[k][a] * m[k][b]).sum();
            if !((d - if a == b { 1.0 } else { 0.0 }).abs() <= 1e-6) {
                return Err("the rotation part is not orthonormal".into());
            }
        }
    }
    if m[3][..3].iter().any(|x| *x != 0.0) || !((m[3][3] - 1.0).abs() <= 1e-12) {
        return Err("the last row must be 0 0 0 1".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str) -> Result<(), String> {
        validate_text(text, Shape::Document, 0).map_err(|e| e.to_string())
    }

    #[test]
    fn accepts_what_plan_writes_and_names_the_first_problem() {
        let pose = "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
        assert_eq!(
            check(&format!(r#"{{"schema":"graspy.grasps","schema_version":2,"grasps":[{{"pose":{pose},"width":0.08,"x":{{"y":[1]}}}}]}}"#)),
            Ok(())
        );
        assert_eq!(check(r#"{"grasps": [{"contacts": [[0, 0]]}]}"#).unwrap_err(), "grasps[0].contacts[0]: expected 3 numbers, got 2");
        assert_eq!(check(r#"{"grasps": [{"id": 3}]}"#).unwrap_err(), "grasps[0]: a grasp needs 'contacts', 'pose' or 'T_object_gripper'");
        assert_eq!(check(r#"{"schema_version": 7, "grasps": []}"#).unwrap_err(), "schema_version: must be 1 or 2, got 7");
        assert_eq!(
            check(r#"{"grasps": [{"contacts": [[0,0,0],[1,0,0]], "normals": [[1,0,0]]}]}"#).unwrap_err(),
            "grasps[0].normals: 1 entries for 2 contacts"
        );
        assert_eq!(
            check(r#"{"grasps": [{"contacts": [[0,0,0]], "normals": [[0,0,0]]}]}"#).unwrap_err(),
            "grasps[0].normals[0]: a normal cannot be zero"
        );
        assert_eq!(
            check(r#"{"grasps": [{"pose": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}"#).unwrap_err(),
            "grasps[0].pose: the rotation part is not orthonormal"
        );
        assert_eq!(
            check(r#"{"grasps": [{"pose": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]}]}"#).unwrap_err(),
            "grasps[0].pose: expected 4 rows of 4 numbers, got 3 rows"
        );
        // The lowest grasp index first, whatever the depth.
        assert_eq!(
            check(r#"{"grasps": [{"contacts": [[0,0,0]]}, {"contacts": [[0,0,"a"]]}, 5]}"#).unwrap_err(),
            "grasps[1].contacts[0]: expected 3 numbers, got a string among them"
        );
        // A top-level key before any grasp.
        assert_eq!(check(r#"{"units": "mm", "grasps": [5]}"#).unwrap_err(), "units: must be 'm', got 'mm'");
        assert!(check(r#"{"grasps": [{"contacts": [[1e400, 0, 0]]}]}"#).unwrap_err().starts_with("not valid JSON: number out of range"));
        assert_eq!(check("[1]").unwrap_err(), "(top level): expected an object, got a list");
    }

    #[test]
    fn batches_and_single_grasps_count_from_their_first_index() {
        assert_eq!(
            validate_text(r#"[{"contacts": [[0,0,0]]}, {"mu": -1, "contacts": [[0,0,0]]}]"#, Shape::Grasps, 100).unwrap_err().to_string(),
            "grasps[101].mu: must be >= 0, got -1 (or a list, one per contact)"
        );
        assert!(validate_text(r#"{"contacts": [[0,0,0]], "mu": [0.5]}"#, Shape::Grasp, 0).is_ok());
        assert_eq!(
            validate_text(r#"{"contacts": [[0,0,0]], "mu": [0.5, 1]}"#, Shape::Grasp, 3).unwrap_err().to_string(),
            "grasps[3].mu: 2 values for 1 contacts"
        );
    }
}
