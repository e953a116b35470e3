//! What the typed parse of a scene cannot see: its size, and keys given twice (a JSON object
//! keeps the last of two equal keys, so `"duration": 1, "duration": 100` would run 100 s
//! without a word).

use super::SceneError;
use serde::de::{DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use std::collections::HashSet;
use std::fmt;

/// Largest scene text accepted (bytes): 10⁵ discs take about 15 MB of JSON, and a file far
/// beyond that is not a hand-written scene.
pub const MAX_SCENE_BYTES: usize = 64 << 20;

/// Refuses a text longer than [`MAX_SCENE_BYTES`] and any object with a key given twice,
/// naming the key's dotted path and the line and column of the second one.
/// serde lets an internally tagged variant without fields take any extra key silently
/// (`{"operator": "bgk", "magic": 0.25}` would run BGK): those keys are refused here, naming them.
pub(super) fn refuse_parameters_of_plain_variants(
    obj: &serde_json::Map<String, serde_json::Value>,
) -> Result<(), SceneError> {
    let plain = |field: &str, v: Option<&serde_json::Value>, tag: &str, variants: &[&str]| {
        let Some(o) = v.and_then(|v| v.as_object()) else { return Ok(()) };
        let Some(name) = o.get(tag).and_then(|t| t.as_str()).filter(|n| variants.contains(n)) else { return Ok(()) };
        match o.keys().find(|k| k.as_str() != tag) {
            Some(k) => Err(SceneError::new(format!("{field}.{k}"), format!("`{name}` takes no parameters"))),
            None => Ok(()),
        }
    };
    plain("collision", obj.get("collision"), "operator", &["bgk", "kbc"])?;
    let sides = obj.get("boundaries").and_then(|b| b.as_object());
    for side in ["west", "east", "south", "north"] {
        plain(&format!("boundaries.{side}"), sides.and_then(|b| b.get(side)), "type", &["periodic", "wall"])?;
    }
    Ok(())
}

pub(super) fn refuse_oversized_or_duplicated(text: &str) -> Result<(), SceneError> {
    if text.len() > MAX_SCENE_BYTES {
        return Err(SceneError::new(
            "",
            format!(
                "the scene is {} bytes ({:.1} MiB), more than the {} MiB a scene may have",
                text.len(),
                text.len() as f64 / (1u64 << 20) as f64,
                MAX_SCENE_BYTES >> 20
            ),
        ));
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let mut duplicate: Option<String> = None;
    let result = Walk { path: String::new(), duplicate: &mut duplicate }.deserialize(&mut de);
    match (result, duplicate) {
        (Err(e), Some(path)) => Err(SceneError::new(
            path,
            format!("is given twice (line {} column {}); give each key once", e.line(), e.column()),
        )),
        // Malformed JSON is reported by the typed parse, with its own message.
        _ => Ok(()),
    }
}

/// Walks any JSON value, failing at the first object key seen twice (recorded in `duplicate`).
struct Walk<'a> {
    path: String,
    duplicate: &'a mut Option<String>,
}

impl<'de> DeserializeSeed<'de> for Walk<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Walk<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, _: bool) -> Result<(), E> {
        Ok(())
    }
    fn visit_i64<E>(self, _: i64) -> Result<(), E> {
        Ok(())
    }
    fn visit_u64<E>(self, _: u64) -> Result<(), E> {
        Ok(())
    }
    fn visit_f64<E>(self, _: f64) -> Result<(), E> {
        Ok(())
    }
    fn visit_str<E>(self, _: &str) -> Result<(), E> {
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let mut k = 0;
        loop {
            let path = format!("{}[{k}]", self.path);
            if seq.next_element_seed(Walk { path, duplicate: &mut *self.duplicate })?.is_none() {
                return Ok(());
            }
            k += 1;
        }
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut seen = HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            let path = if self.path.is_empty() { key.clone() } else { format!("{}.{key}", self.path) };
            if !seen.insert(key) {
                *self.duplicate = Some(path);
                return Err(serde::de::Error::custom("duplicate key"));
            }
            map.next_value_seed(Walk { path, duplicate: &mut *self.duplicate })?;
        }
        Ok(())
    }
}
