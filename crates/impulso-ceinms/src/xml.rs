//! The XML layer shared by every CEINMS file: elements with located errors on the reading side
//! (`Element`), an indenting writer with round-trip numbers on the writing side (`XmlWriter`).

use std::path::{Path, PathBuf};

use roxmltree::{Document, Node};

use crate::error::{CeinmsError, Result};

/// Reads a file and hands its root element to `read`; every error names the file.
pub(crate) fn read_xml_file<T>(
    path: &Path,
    read: impl FnOnce(Element<'_, '_>) -> Result<T>,
) -> Result<T> {
    let text = impulso_io::read_text(path)?;
    parse_xml(&text, path, read)
}

/// Parses XML text and hands its root element to `read`; `path` is used in messages only.
pub(crate) fn parse_xml<T>(
    text: &str,
    path: &Path,
    read: impl FnOnce(Element<'_, '_>) -> Result<T>,
) -> Result<T> {
    let doc = Document::parse(text).map_err(|e| {
        let pos = e.pos();
        CeinmsError::Xml {
            path: path.to_path_buf(),
            line: pos.row,
            column: pos.col,
            message: e.to_string(),
        }
    })?;
    let file = XmlFile {
        doc: &doc,
        path: path.to_path_buf(),
    };
    read(Element {
        file: &file,
        node: doc.root_element(),
    })
}

/// A parsed document and where it came from.
pub(crate) struct XmlFile<'a, 'input> {
    doc: &'a Document<'input>,
    path: PathBuf,
}

/// One element of a CEINMS file, able to report errors at its own position.
#[derive(Clone, Copy)]
pub(crate) struct Element<'a, 'input> {
    file: &'a XmlFile<'a, 'input>,
    node: Node<'a, 'input>,
}

impl<'a, 'input> Element<'a, 'input> {
    /// The tag name.
    pub fn tag(&self) -> &'a str {
        self.node.tag_name().name()
    }

    /// An error located at this element.
    pub fn error(&self, message: impl Into<String>) -> CeinmsError {
        let pos = self.file.doc.text_pos_at(self.node.range().start);
        CeinmsError::Xml {
            path: self.file.path.clone(),
            line: pos.row,
            column: pos.col,
            message: message.into(),
        }
    }

    /// The element children, in document order.
    pub fn children(&self) -> impl Iterator<Item = Element<'a, 'input>> + 'a {
        let file = self.file;
        self.node
            .children()
            .filter(Node::is_element)
            .map(move |node| Element { file, node })
    }

    /// The first child named `tag`.
    pub fn child(&self, tag: &str) -> Option<Element<'a, 'input>> {
        self.children().find(|c| c.tag() == tag)
    }

    /// The first child named one of `tags` (a file may spell a tag more than one way).
    pub fn child_any(&self, tags: &[&str]) -> Option<Element<'a, 'input>> {
        self.children().find(|c| tags.contains(&c.tag()))
    }

    /// The child named `tag`, or an error saying that it is missing.
    pub fn required(&self, tag: &str) -> Result<Element<'a, 'input>> {
        self.child(tag)
            .ok_or_else(|| self.error(format!("<{}> has no <{tag}>", self.tag())))
    }

    /// The child named one of `tags`, or an error naming the first.
    pub fn required_any(&self, tags: &[&str]) -> Result<Element<'a, 'input>> {
        self.child_any(tags)
            .ok_or_else(|| self.error(format!("<{}> has no <{}>", self.tag(), tags[0])))
    }

    /// Every child named `tag`.
    pub fn all(&self, tag: &'a str) -> impl Iterator<Item = Element<'a, 'input>> + 'a {
        self.children().filter(move |c| c.tag() == tag)
    }

    /// The one element child of a choice (`<tendon><stiff/></tendon>`), which must be one of
    /// `allowed`.
    pub fn choice(&self, allowed: &[&str]) -> Result<Element<'a, 'input>> {
        let mut children = self.children();
        let first = children.next().ok_or_else(|| {
            self.error(format!(
                "<{}> must hold one of <{}>",
                self.tag(),
                allowed.join(">, <")
            ))
        })?;
        if let Some(extra) = children.next() {
            return Err(extra.error(format!(
                "<{}> must hold a single choice, found <{}> after <{}>",
                self.tag(),
                extra.tag(),
                first.tag()
            )));
        }
        if !allowed.contains(&first.tag()) {
            return Err(first.error(format!(
                "<{}> in <{}> is not one of <{}>",
                first.tag(),
                self.tag(),
                allowed.join(">, <")
            )));
        }
        Ok(first)
    }

    /// Fails on any child whose tag is not in `allowed` (CEINMS validates its files against
    /// XML schemas, so a misspelt tag is an error there too, not a silently ignored value).
    pub fn only(&self, allowed: &[&str]) -> Result<()> {
        match self.children().find(|c| !allowed.contains(&c.tag())) {
            Some(c) => Err(c.error(format!(
                "unexpected <{}> in <{}> (expected <{}>)",
                c.tag(),
                self.tag(),
                allowed.join(">, <")
            ))),
            None => Ok(()),
        }
    }

    /// The text, trimmed (empty when there is none).
    pub fn text(&self) -> &'a str {
        self.node.text().unwrap_or("").trim()
    }

    /// The text, which must not be empty.
    pub fn token(&self) -> Result<String> {
        let t = self.text();
        if t.is_empty() {
            Err(self.error(format!("<{}> is empty", self.tag())))
        } else {
            Ok(t.to_string())
        }
    }

    /// The whitespace-separated words of the text.
    pub fn tokens(&self) -> Vec<String> {
        self.text().split_whitespace().map(str::to_string).collect()
    }

    /// The text as one finite number.
    pub fn number(&self) -> Result<f64> {
        parse_finite(self.text()).ok_or_else(|| {
            self.error(format!(
                "<{}> holds '{}', not a finite number",
                self.tag(),
                self.text()
            ))
        })
    }

    /// The text as whitespace-separated finite numbers.
    pub fn numbers(&self) -> Result<Vec<f64>> {
        self.text()
            .split_whitespace()
            .map(|word| {
                parse_finite(word).ok_or_else(|| {
                    self.error(format!(
                        "<{}> holds '{word}', not a finite number",
                        self.tag()
                    ))
                })
            })
            .collect()
    }

    /// The number held by the child `tag`, which must exist.
    pub fn number_of(&self, tag: &str) -> Result<f64> {
        self.required(tag)?.number()
    }

    /// The number held by the child `tag`, when it exists.
    pub fn optional_number_of(&self, tag: &str) -> Result<Option<f64>> {
        self.child(tag).map(|c| c.number()).transpose()
    }

    /// An attribute.
    pub fn attribute(&self, name: &str) -> Option<&'a str> {
        self.node.attribute(name)
    }
}

fn parse_finite(word: &str) -> Option<f64> {
    word.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Writes indented XML, two spaces a level, as CEINMS's own files are laid out.
pub(crate) struct XmlWriter {
    out: String,
    open: Vec<&'static str>,
}

impl XmlWriter {
    /// A document with the XML declaration CEINMS writes.
    pub fn new() -> Self {
        XmlWriter {
            out: "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n".to_string(),
            open: Vec::new(),
        }
    }

    fn indent(&mut self) {
        for _ in 0..self.open.len() {
            self.out.push_str("  ");
        }
    }

    /// Opens `<tag attr="value" …>`.
    pub fn open(&mut self, tag: &'static str, attributes: &[(&str, &str)]) {
        self.indent();
        self.out.push('<');
        self.out.push_str(tag);
        self.push_attributes(attributes);
        self.out.push_str(">\n");
        self.open.push(tag);
    }

    /// Closes the innermost open element.
    pub fn close(&mut self) {
        if let Some(tag) = self.open.pop() {
            self.indent();
            self.out.push_str("</");
            self.out.push_str(tag);
            self.out.push_str(">\n");
        }
    }

    /// `<tag attr="value" …>text</tag>`, or `<tag/>` when the text is empty.
    pub fn leaf(&mut self, tag: &str, attributes: &[(&str, &str)], text: &str) {
        self.indent();
        self.out.push('<');
        self.out.push_str(tag);
        self.push_attributes(attributes);
        if text.is_empty() {
            self.out.push_str("/>\n");
        } else {
            self.out.push('>');
            self.out.push_str(&escape(text));
            self.out.push_str("</");
            self.out.push_str(tag);
            self.out.push_str(">\n");
        }
    }

    /// `<tag>number</tag>`, the number written so that it reads back exactly.
    pub fn number(&mut self, tag: &str, value: f64) {
        self.leaf(tag, &[], &impulso_io::format_number(value));
    }

    /// `<tag>n1 n2 …</tag>`, each number written so that it reads back exactly.
    pub fn numbers(&mut self, tag: &str, values: &[f64]) {
        let text: Vec<String> = values
            .iter()
            .map(|v| impulso_io::format_number(*v))
            .collect();
        self.leaf(tag, &[], &text.join(" "));
    }

    /// The finished text (every open element closed).
    pub fn finish(mut self) -> String {
        while !self.open.is_empty() {
            self.close();
        }
        self.out
    }

    fn push_attributes(&mut self, attributes: &[(&str, &str)]) {
        for (name, value) in attributes {
            self.out.push(' ');
            self.out.push_str(name);
            self.out.push_str("=\"");
            self.out.push_str(&escape(value));
            self.out.push('"');
        }
    }
}

fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(ch),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_root<T>(text: &str, f: impl FnOnce(Element<'_, '_>) -> Result<T>) -> Result<T> {
        parse_xml(text, Path::new("t.xml"), f)
    }

    #[test]
    fn errors_are_located() {
        let err = with_root("<a>\n  <b>x1</b>\n</a>", |root| root.number_of("b")).unwrap_err();
        assert_eq!(
            err.to_string(),
            "t.xml:2:3: <b> holds 'x1', not a finite number"
        );
        let err = with_root("<a>\n</a>", |root| root.number_of("c")).unwrap_err();
        assert_eq!(err.to_string(), "t.xml:1:1: <a> has no <c>");
        let err = with_root("<a><b>", |_| Ok(())).unwrap_err();
        assert!(err.to_string().starts_with("t.xml:1:"), "{err}");
    }

    #[test]
    fn choices_and_unknown_tags() {
        let tag = with_root("<t><stiff/></t>", |r| {
            Ok(r.choice(&["stiff", "elastic"])?.tag().to_string())
        });
        assert_eq!(tag.unwrap(), "stiff");
        assert!(with_root("<t><rigid/></t>", |r| r.choice(&["stiff"]).map(|_| ())).is_err());
        assert!(
            with_root("<t><stiff/><stiff/></t>", |r| r
                .choice(&["stiff"])
                .map(|_| ()))
            .is_err()
        );
        let err = with_root("<m><nmae>x</nmae></m>", |r| r.only(&["name"])).unwrap_err();
        assert!(
            err.to_string().contains("unexpected <nmae> in <m>"),
            "{err}"
        );
    }

    #[test]
    fn writer_escapes_and_round_trips_numbers() {
        let mut w = XmlWriter::new();
        w.open("a", &[("id", "x<y")]);
        w.number("n", 0.1 + 0.2);
        w.numbers("v", &[1.0, -1e-300]);
        w.leaf("e", &[], "");
        let text = w.finish();
        let (n, v) = with_root(&text, |r| {
            Ok((r.number_of("n")?, r.required("v")?.numbers()?))
        })
        .unwrap();
        assert_eq!(n, 0.1 + 0.2);
        assert_eq!(v, vec![1.0, -1e-300]);
        assert!(
            text.contains("<a id=\"x&lt;y\">") && text.contains("  <e/>"),
            "{text}"
        );
    }
}
