//! Tables in the paper's formats, rendered three ways: aligned text for the terminal,
//! Markdown for the report and docs, CSV for machines.

use std::fmt::Write as _;

/// One table: a file stem, a title, a header row and rows of cells.
#[derive(Debug, Clone)]
pub struct Table {
    /// File stem under `target/validation/` (`<stem>.md`, `<stem>.csv`).
    pub stem: String,
    /// Title, e.g. "Table A3 (XP-driven): …".
    pub title: String,
    /// Column headers.
    pub header: Vec<String>,
    /// Rows, each as many cells as the header.
    pub rows: Vec<Vec<String>>,
    /// Lines printed under the table.
    pub notes: Vec<String>,
}

impl Table {
    /// An empty table with these headers.
    pub fn new(stem: &str, title: impl Into<String>, header: &[impl AsRef<str>]) -> Self {
        Table {
            stem: stem.to_string(),
            title: title.into(),
            header: header.iter().map(|h| h.as_ref().to_string()).collect(),
            rows: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Appends a row (padded or cut to the header's width).
    pub fn row(&mut self, cells: Vec<String>) {
        let mut cells = cells;
        cells.resize(self.header.len(), String::new());
        self.rows.push(cells);
    }

    /// Appends a note.
    pub fn note(&mut self, note: impl Into<String>) {
        self.notes.push(note.into());
    }

    fn widths(&self) -> Vec<usize> {
        let mut w: Vec<usize> = self.header.iter().map(|h| h.chars().count()).collect();
        for row in &self.rows {
            for (wi, cell) in w.iter_mut().zip(row) {
                *wi = (*wi).max(cell.chars().count());
            }
        }
        w
    }

    /// Aligned text: first column left-aligned, the others right-aligned.
    pub fn to_terminal(&self) -> String {
        let w = self.widths();
        let line = |cells: &[String]| {
            let mut s = String::from("  ");
            for (i, (cell, width)) in cells.iter().zip(&w).enumerate() {
                let pad = width.saturating_sub(cell.chars().count());
                if i == 0 {
                    s.push_str(cell);
                    s.push_str(&" ".repeat(pad));
                } else {
                    s.push_str("  ");
                    s.push_str(&" ".repeat(pad));
                    s.push_str(cell);
                }
            }
            s.trim_end().to_string()
        };
        let mut out = format!("{}\n", self.title);
        out.push_str(&line(&self.header));
        out.push('\n');
        let total: usize = w.iter().sum::<usize>() + 2 * w.len().saturating_sub(1);
        out.push_str(&format!("  {}\n", "-".repeat(total)));
        for row in &self.rows {
            out.push_str(&line(row));
            out.push('\n');
        }
        for note in &self.notes {
            out.push_str(&format!("  {note}\n"));
        }
        out
    }

    /// A Markdown table with the title as a heading line and the notes below.
    pub fn to_markdown(&self) -> String {
        let cell = |c: &str| c.replace('|', "\\|");
        let mut out = format!("**{}**\n\n", self.title);
        let _ = writeln!(
            out,
            "| {} |",
            self.header
                .iter()
                .map(|h| cell(h))
                .collect::<Vec<_>>()
                .join(" | ")
        );
        let _ = writeln!(
            out,
            "|{}",
            self.header
                .iter()
                .enumerate()
                .map(|(i, _)| if i == 0 { "---|" } else { "---:|" })
                .collect::<String>()
        );
        for row in &self.rows {
            let _ = writeln!(
                out,
                "| {} |",
                row.iter().map(|c| cell(c)).collect::<Vec<_>>().join(" | ")
            );
        }
        if !self.notes.is_empty() {
            out.push('\n');
            for note in &self.notes {
                let _ = writeln!(out, "{note}  ");
            }
        }
        out
    }

    /// CSV (RFC 4180 quoting), header first; the title and notes are not included.
    pub fn to_csv(&self) -> String {
        let field = |c: &str| {
            if c.contains([',', '"', '\n']) {
                format!("\"{}\"", c.replace('"', "\"\""))
            } else {
                c.to_string()
            }
        };
        let mut out = String::new();
        for row in std::iter::once(&self.header).chain(&self.rows) {
            let _ = writeln!(
                out,
                "{}",
                row.iter().map(|c| field(c)).collect::<Vec<_>>().join(",")
            );
        }
        out
    }

    /// An HTML `<table>` with the title as caption and the notes below.
    pub fn to_html(&self) -> String {
        let mut out = format!(
            "<table>\n<caption>{}</caption>\n<thead><tr>",
            escape(&self.title)
        );
        for h in &self.header {
            let _ = write!(out, "<th>{}</th>", escape(h));
        }
        out.push_str("</tr></thead>\n<tbody>\n");
        for row in &self.rows {
            out.push_str("<tr>");
            for (i, c) in row.iter().enumerate() {
                let class = if c.ends_with('*') {
                    " class=\"miss\""
                } else {
                    ""
                };
                if i == 0 {
                    let _ = write!(out, "<th>{}</th>", escape(c));
                } else {
                    let _ = write!(out, "<td{class}>{}</td>", escape(c));
                }
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</tbody>\n</table>\n");
        for note in &self.notes {
            let _ = writeln!(out, "<p class=\"note\">{}</p>", escape(note));
        }
        out
    }
}

/// Escapes text for HTML.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_renderings_agree_on_the_cells() {
        let mut t = Table::new("t", "A table", &["DOF", "R²", "NRMSD"]);
        t.row(vec!["HipFE".into(), "0.80".into(), "0.15".into()]);
        t.row(vec!["Knee, FE".into(), "0.40*".into()]);
        t.note("* below the paper's bar");
        let text = t.to_terminal();
        assert!(text.contains("HipFE") && text.contains("0.15"));
        let md = t.to_markdown();
        assert!(md.contains("| HipFE | 0.80 | 0.15 |"));
        assert!(md.contains("|---|---:|---:|"));
        let csv = t.to_csv();
        assert_eq!(csv, "DOF,R²,NRMSD\nHipFE,0.80,0.15\n\"Knee, FE\",0.40*,\n");
        let html = t.to_html();
        assert!(html.contains("<td class=\"miss\">0.40*</td>"));
    }
}
