//! JSON a person can read: objects one field per line, in the order the types declare them,
//! short objects and arrays of numbers on one line (long arrays wrapped), numbers written so
//! that they read back exactly.

use serde::Serialize;
use serde::de::{Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};

use crate::{ModelError, Result};

/// Widest line the writer aims for.
const WIDTH: usize = 100;

/// A JSON document in document order (serde_json's `Value` sorts object keys).
pub(crate) enum Node {
    /// A number, string, boolean or null.
    Scalar(serde_json::Value),
    Array(Vec<Node>),
    Object(Vec<(String, Node)>),
}

struct NodeVisitor;

fn text<T: Serialize + ?Sized>(value: &T) -> String {
    // Numbers, strings and booleans always serialise.
    serde_json::to_string(value).unwrap_or_default()
}

impl<'de> Visitor<'de> for NodeVisitor {
    type Value = Node;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> std::result::Result<Node, E> {
        Ok(Node::Scalar(v.into()))
    }
    fn visit_i64<E>(self, v: i64) -> std::result::Result<Node, E> {
        Ok(Node::Scalar(v.into()))
    }
    fn visit_u64<E>(self, v: u64) -> std::result::Result<Node, E> {
        Ok(Node::Scalar(v.into()))
    }
    fn visit_f64<E>(self, v: f64) -> std::result::Result<Node, E> {
        Ok(Node::Scalar(v.into()))
    }
    fn visit_str<E>(self, v: &str) -> std::result::Result<Node, E> {
        Ok(Node::Scalar(v.into()))
    }
    fn visit_unit<E>(self) -> std::result::Result<Node, E> {
        Ok(Node::Scalar(serde_json::Value::Null))
    }
    fn visit_none<E>(self) -> std::result::Result<Node, E> {
        Ok(Node::Scalar(serde_json::Value::Null))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Node, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element()? {
            items.push(item);
        }
        Ok(Node::Array(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Node, A::Error> {
        let mut fields = Vec::new();
        while let Some((key, value)) = map.next_entry::<String, Node>()? {
            fields.push((key, value));
        }
        Ok(Node::Object(fields))
    }
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Node, D::Error> {
        d.deserialize_any(NodeVisitor)
    }
}

impl Serialize for Node {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::{SerializeMap, SerializeSeq};
        match self {
            Node::Scalar(v) => v.serialize(s),
            Node::Array(items) => {
                let mut seq = s.serialize_seq(Some(items.len()))?;
                for item in items {
                    seq.serialize_element(item)?;
                }
                seq.end()
            }
            Node::Object(fields) => {
                let mut map = s.serialize_map(Some(fields.len()))?;
                for (k, v) in fields {
                    map.serialize_entry(k, v)?;
                }
                map.end()
            }
        }
    }
}

impl Node {
    fn is_scalar(&self) -> bool {
        matches!(self, Node::Scalar(_))
    }

    /// The node on one line, if it is short and flat enough to be read that way.
    fn inline(&self) -> Option<String> {
        match self {
            Node::Scalar(v) => Some(text(v)),
            Node::Array(items) if items.iter().all(Node::is_scalar) => Some(format!(
                "[{}]",
                items
                    .iter()
                    .filter_map(Node::inline)
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
            Node::Object(fields) if fields.iter().all(|(_, v)| v.is_scalar()) => {
                let body: Vec<String> = fields
                    .iter()
                    .filter_map(|(k, v)| Some(format!("{}: {}", text(k), v.inline()?)))
                    .collect();
                Some(format!("{{{}}}", body.join(", ")))
            }
            _ => None,
        }
    }

    fn write(&self, out: &mut String, indent: usize) {
        // The column the node starts at (after its key).
        let start = out.len() - out.rfind('\n').map_or(0, |i| i + 1);
        if let Some(line) = self.inline()
            && start + line.len() <= WIDTH
        {
            out.push_str(&line);
            return;
        }
        let pad = " ".repeat(indent + 2);
        match self {
            Node::Scalar(v) => out.push_str(&text(v)),
            Node::Array(items) if items.iter().all(Node::is_scalar) => {
                // A long list of numbers: wrapped, several per line.
                out.push('[');
                let mut column = start + 1;
                for (i, item) in items.iter().enumerate() {
                    let s = item.inline().unwrap_or_default();
                    if i > 0 {
                        out.push(',');
                        // Room for this item, its separator and a comma after it.
                        if column + s.len() + 3 > WIDTH {
                            out.push('\n');
                            out.push_str(&pad);
                            column = pad.len();
                        } else {
                            out.push(' ');
                            column += 2;
                        }
                    }
                    out.push_str(&s);
                    column += s.len();
                }
                out.push(']');
            }
            Node::Array(items) => {
                out.push_str("[\n");
                for (i, item) in items.iter().enumerate() {
                    out.push_str(&pad);
                    item.write(out, indent + 2);
                    out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
                }
                out.push_str(&" ".repeat(indent));
                out.push(']');
            }
            Node::Object(fields) => {
                out.push_str("{\n");
                for (i, (key, value)) in fields.iter().enumerate() {
                    out.push_str(&pad);
                    out.push_str(&text(key));
                    out.push_str(": ");
                    value.write(out, indent + 2);
                    out.push_str(if i + 1 < fields.len() { ",\n" } else { "\n" });
                }
                out.push_str(&" ".repeat(indent));
                out.push('}');
            }
        }
    }
}

/// `value` as readable JSON text, ending with a newline. `what` names it in errors.
pub(crate) fn to_readable_json<T: Serialize>(value: &T, what: &str) -> Result<String> {
    let compact = serde_json::to_string(value).map_err(|e| ModelError::json(what, e))?;
    let node: Node = serde_json::from_str(&compact).map_err(|e| ModelError::json(what, e))?;
    let mut out = String::with_capacity(compact.len() * 5 / 4);
    node.write(&mut out, 0);
    out.push('\n');
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Example {
        zeta: String,
        alpha: Vec<f64>,
        nested: Vec<Inner>,
    }

    #[derive(Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Inner {
        c1: f64,
        label: String,
    }

    #[test]
    fn order_layout_and_exact_numbers() {
        let value = Example {
            zeta: "first \"quoted\"".into(),
            alpha: (0..60).map(|i| 0.1 * i as f64 + 1e-17).collect(),
            nested: vec![Inner {
                c1: -0.5,
                label: "x".into(),
            }],
        };
        let text = to_readable_json(&value, "example").unwrap();
        // Declaration order, not alphabetical.
        assert!(text.find("zeta").unwrap() < text.find("alpha").unwrap());
        // A small object on one line, long numeric arrays wrapped within the width.
        assert!(text.contains(r#"{"c1": -0.5, "label": "x"}"#), "{text}");
        assert!(text.lines().all(|l| l.len() <= WIDTH), "{text}");
        assert!(text.lines().count() < 20, "{text}");
        let back: Example = serde_json::from_str(&text).unwrap();
        assert_eq!(back, value);
    }
}
