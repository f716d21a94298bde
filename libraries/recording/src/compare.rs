//! Replayed outputs against recorded ones, topic by topic and message by message.

use crate::Replayed;
use serde_json::Value;
use std::collections::BTreeMap;

/// Fields that measure the machine, not the computation: never compared.
const VOLATILE: &[(&str, &[&str])] =
    &[("graspflow_msgs/msg/TrajectoryTiming", &["inference_secs", "frame_to_trajectory_secs"])];

#[derive(Clone, Debug, PartialEq)]
pub struct Difference {
    pub topic: String,
    /// The message's index on its topic; `None` for a difference in counts.
    pub index: Option<usize>,
    pub what: String,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.index {
            Some(i) => write!(f, "{} message #{i}: {}", self.topic, self.what),
            None => write!(f, "{}: {}", self.topic, self.what),
        }
    }
}

fn by_topic(messages: &[Replayed]) -> BTreeMap<&str, Vec<&Replayed>> {
    let mut topics: BTreeMap<&str, Vec<&Replayed>> = BTreeMap::new();
    for message in messages {
        topics.entry(message.topic.as_str()).or_default().push(message);
    }
    topics
}

/// Every difference between `expected` and `actual` on the topics either holds; numbers within
/// `tolerance` of each other are equal. Messages with a header are paired by stamp (a missing
/// one is one difference, not a shift of all that follow); others by their order.
pub fn compare(expected: &[Replayed], actual: &[Replayed], tolerance: f64) -> Vec<Difference> {
    let (expected, actual) = (by_topic(expected), by_topic(actual));
    let topics: std::collections::BTreeSet<&str> = expected.keys().chain(actual.keys()).copied().collect();
    let mut differences = Vec::new();
    for topic in topics {
        let want = expected.get(topic).map_or(&[][..], Vec::as_slice);
        let got = heard_from_first(want, actual.get(topic).map_or(&[][..], Vec::as_slice));
        let mut note = |index, what| differences.push(Difference { topic: topic.to_string(), index, what });
        if want.len() != got.len() {
            note(None, format!("{} messages expected, {} replayed", want.len(), got.len()));
        }
        for (index, pair) in pairs(want, &got).into_iter().enumerate() {
            let what = match pair {
                (Some(w), Some(g)) => differ(w, g, tolerance),
                (Some(w), None) => Some(format!("stamped {} ns: not replayed", stamp(w).unwrap_or(0))),
                (None, Some(g)) => {
                    Some(format!("stamped {} ns: replayed, not expected", stamp(g).unwrap_or(0)))
                }
                (None, None) => None,
            };
            if let Some(what) = what {
                note(Some(index), what);
            }
        }
    }
    differences
}

/// The replayed messages from the first recorded stamp on: a recorder hears a zenoh topic only
/// once its subscription reached the publisher, so the outputs of a recording's first frames may be
/// missing while its inputs are there, and replaying those inputs is not a difference.
fn heard_from_first<'m>(want: &[&'m Replayed], got: &[&'m Replayed]) -> Vec<&'m Replayed> {
    let first = want.iter().map(|m| stamp(m)).collect::<Option<Vec<u64>>>().and_then(|s| s.into_iter().min());
    match first {
        Some(first) => got.iter().filter(|m| stamp(m).is_none_or(|s| s >= first)).copied().collect(),
        None => got.to_vec(),
    }
}

fn stamp(message: &Replayed) -> Option<u64> {
    crate::header_stamp_nanos(message.info, &message.data)
}

type Pair<'a> = (Option<&'a Replayed>, Option<&'a Replayed>);

/// Expected and replayed messages side by side: by stamp when all have one, else by index.
fn pairs<'a>(want: &[&'a Replayed], got: &[&'a Replayed]) -> Vec<Pair<'a>> {
    let stamped = want.iter().chain(got).all(|m| stamp(m).is_some());
    if !stamped {
        let n = want.len().max(got.len());
        return (0..n).map(|i| (want.get(i).copied(), got.get(i).copied())).collect();
    }
    let mut by_stamp: BTreeMap<u64, (Vec<&'a Replayed>, Vec<&'a Replayed>)> = BTreeMap::new();
    want.iter().for_each(|m| by_stamp.entry(stamp(m).unwrap_or(0)).or_default().0.push(m));
    got.iter().for_each(|m| by_stamp.entry(stamp(m).unwrap_or(0)).or_default().1.push(m));
    let mut out = Vec::new();
    for (w, g) in by_stamp.into_values() {
        let n = w.len().max(g.len());
        out.extend((0..n).map(|i| (w.get(i).copied(), g.get(i).copied())));
    }
    out
}

fn differ(want: &Replayed, got: &Replayed, tolerance: f64) -> Option<String> {
    if want.data == got.data {
        return None;
    }
    if want.info.name != got.info.name {
        return Some(format!("type {} expected, {} replayed", want.info.name, got.info.name));
    }
    let decode = |m: &Replayed| (m.info.decode_json)(&m.data).map(|v| strip_volatile(m.info.name, v));
    match (decode(want), decode(got)) {
        (Ok(w), Ok(g)) => first_difference("", &w, &g, tolerance),
        (Err(err), _) => Some(format!("the expected message does not decode: {err}")),
        (_, Err(err)) => Some(format!("the replayed message does not decode: {err}")),
    }
}

fn strip_volatile(type_name: &str, mut value: Value) -> Value {
    if let (Some((_, fields)), Some(object)) =
        (VOLATILE.iter().find(|(name, _)| *name == type_name), value.as_object_mut())
    {
        fields.iter().for_each(|field| {
            object.remove(*field);
        });
    }
    value
}

fn first_difference(path: &str, want: &Value, got: &Value, tolerance: f64) -> Option<String> {
    match (want, got) {
        (Value::Number(w), Value::Number(g)) => {
            let (w, g) = (w.as_f64().unwrap_or(f64::NAN), g.as_f64().unwrap_or(f64::NAN));
            let same = w == g || (w - g).abs() <= tolerance;
            (!same).then(|| format!("{path}: expected {w}, replayed {g}"))
        }
        (Value::Array(w), Value::Array(g)) if w.len() == g.len() => w
            .iter()
            .zip(g)
            .enumerate()
            .find_map(|(i, (w, g))| first_difference(&format!("{path}/{i}"), w, g, tolerance)),
        (Value::Object(w), Value::Object(g)) if w.len() == g.len() => {
            w.iter().find_map(|(key, w)| match g.get(key) {
                Some(g) => first_difference(&format!("{path}/{key}"), w, g, tolerance),
                None => Some(format!("{path}/{key}: missing in the replayed message")),
            })
        }
        (w, g) if w == g => None,
        (w, g) => Some(format!(
            "{}: expected {}, replayed {}",
            if path.is_empty() { "/" } else { path },
            short(w),
            short(g)
        )),
    }
}

fn short(value: &Value) -> String {
    let text = value.to_string();
    if text.len() > 80 {
        format!("{}...", text.chars().take(77).collect::<String>())
    } else {
        text
    }
}
