//! The report: sections of text, tables and figures, printed to the terminal as they come and
//! written under `target/validation/` (each table as `<stem>.md` and `<stem>.csv`, each figure
//! as `<stem>.svg`, everything together in `report.md` and a self-contained `report.html`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use super::table::{Table, escape};

enum Block {
    Text(String),
    Table(Table),
    Figure {
        stem: String,
        caption: String,
        svg: String,
    },
}

struct Section {
    title: String,
    blocks: Vec<Block>,
}

/// Collects and writes the report.
pub struct Report {
    dir: PathBuf,
    title: String,
    sections: Vec<Section>,
    written: Vec<PathBuf>,
}

impl Report {
    /// A report written into `dir`, emptied first (so that nothing from an earlier run is
    /// taken for an output of this one).
    pub fn new(dir: &Path, title: impl Into<String>) -> Result<Self> {
        if dir.exists() {
            std::fs::remove_dir_all(dir).with_context(|| format!("emptying {}", dir.display()))?;
        }
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let title = title.into();
        println!("{title}");
        Ok(Report {
            dir: dir.to_path_buf(),
            title,
            sections: Vec::new(),
            written: Vec::new(),
        })
    }

    /// Every file written so far.
    pub fn written(&self) -> &[PathBuf] {
        &self.written
    }

    /// Starts a section.
    pub fn section(&mut self, title: impl Into<String>) {
        let title = title.into();
        println!("\n== {title}");
        self.sections.push(Section {
            title,
            blocks: Vec::new(),
        });
    }

    fn push(&mut self, block: Block) {
        if self.sections.is_empty() {
            self.sections.push(Section {
                title: String::new(),
                blocks: Vec::new(),
            });
        }
        if let Some(s) = self.sections.last_mut() {
            s.blocks.push(block);
        }
    }

    /// A paragraph (printed indented).
    pub fn text(&mut self, text: impl Into<String>) {
        let text = text.into();
        for line in text.lines() {
            println!("   {line}");
        }
        self.push(Block::Text(text));
    }

    /// A table: printed, written as Markdown and CSV.
    pub fn table(&mut self, table: Table) -> Result<()> {
        println!();
        print!("{}", table.to_terminal());
        self.write(&format!("{}.md", table.stem), &table.to_markdown())?;
        self.write(&format!("{}.csv", table.stem), &table.to_csv())?;
        self.push(Block::Table(table));
        Ok(())
    }

    /// A figure: written as SVG.
    pub fn figure(&mut self, stem: &str, caption: impl Into<String>, svg: String) -> Result<()> {
        let caption = caption.into();
        self.write(&format!("{stem}.svg"), &svg)?;
        println!("   figure {stem}.svg: {caption}");
        self.push(Block::Figure {
            stem: stem.to_string(),
            caption,
            svg,
        });
        Ok(())
    }

    /// Writes a file of the report directory atomically.
    pub fn write(&mut self, name: &str, text: &str) -> Result<()> {
        let path = self.dir.join(name);
        impulso_io::atomic_write(&path, text.as_bytes())?;
        self.written.push(path);
        Ok(())
    }

    /// Writes `report.md` and `report.html`.
    pub fn finish(&mut self) -> Result<()> {
        let md = self.markdown();
        let html = self.html();
        self.write("report.md", &md)?;
        self.write("report.html", &html)?;
        Ok(())
    }

    fn markdown(&self) -> String {
        let mut out = format!("# {}\n\n", self.title);
        for s in &self.sections {
            if !s.title.is_empty() {
                let _ = writeln!(out, "## {}\n", s.title);
            }
            for b in &s.blocks {
                match b {
                    Block::Text(t) => {
                        let _ = writeln!(out, "{t}\n");
                    }
                    Block::Table(t) => {
                        let _ = writeln!(out, "{}", t.to_markdown());
                    }
                    Block::Figure { stem, caption, .. } => {
                        let _ = writeln!(out, "![{caption}]({stem}.svg)\n\n*{caption}*\n");
                    }
                }
            }
        }
        out
    }

    fn html(&self) -> String {
        let mut out = format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>\n{}\n</style>\n</head>\n<body>\n<h1>{}</h1>\n",
            escape(&self.title),
            STYLE,
            escape(&self.title)
        );
        out.push_str("<nav><ol>\n");
        for (i, s) in self.sections.iter().enumerate() {
            let _ = writeln!(out, "<li><a href=\"#s{i}\">{}</a></li>", escape(&s.title));
        }
        out.push_str("</ol></nav>\n");
        for (i, s) in self.sections.iter().enumerate() {
            let _ = writeln!(out, "<section id=\"s{i}\">\n<h2>{}</h2>", escape(&s.title));
            for b in &s.blocks {
                match b {
                    Block::Text(t) => {
                        let _ = writeln!(out, "<p>{}</p>", escape(t).replace('\n', "<br>\n"));
                    }
                    Block::Table(t) => out.push_str(&t.to_html()),
                    Block::Figure { stem, caption, svg } => {
                        // Inline, so the report is one file; the XML prologue is dropped.
                        let body = svg.find("<svg").map_or(svg.as_str(), |start| &svg[start..]);
                        let _ = writeln!(
                            out,
                            "<figure id=\"{stem}\">\n{body}\n<figcaption>{}</figcaption>\n</figure>",
                            escape(caption)
                        );
                    }
                }
            }
            out.push_str("</section>\n");
        }
        out.push_str("</body>\n</html>\n");
        out
    }
}

const STYLE: &str = "body { font-family: sans-serif; max-width: 1400px; margin: 2em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
caption { text-align: left; font-weight: bold; padding: 0.3em 0; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; }
td { text-align: right; font-variant-numeric: tabular-nums; }
td.miss { background: #fbe3e3; }
thead th { background: #f2f2f2; }
p.note { font-size: 0.85em; color: #555; margin: 0.2em 0; }
figure { margin: 1.5em 0; overflow-x: auto; }
figcaption { font-size: 0.9em; color: #444; }
nav ol { columns: 2; }";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_every_part() {
        let dir = std::env::temp_dir().join(format!("impulso-report-{}", std::process::id()));
        let mut r = Report::new(&dir, "Validation").unwrap();
        r.section("Test 1");
        r.text("a <b> & c");
        let mut t = Table::new("t1", "Table 1", &["a", "b"]);
        t.row(vec!["x".into(), "1".into()]);
        r.table(t).unwrap();
        r.figure(
            "f1",
            "A figure",
            "<?xml version=\"1.0\"?><svg></svg>".into(),
        )
        .unwrap();
        r.finish().unwrap();
        let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
        assert!(html.contains("a &lt;b&gt; &amp; c") && html.contains("<figure id=\"f1\">\n<svg>"));
        assert!(dir.join("t1.csv").exists() && dir.join("t1.md").exists());
        let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
        assert!(md.contains("## Test 1") && md.contains("![A figure](f1.svg)"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
