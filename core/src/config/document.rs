//! [`Document`]: a TOML file parsed twice — into values for `serde`, and into a span tree so
//! that any key path can be turned back into a line and column.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::de::DeserializeOwned;

use super::error::{ConfigError, Location};

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Step {
    Key(String),
    Index(usize),
}

/// A parsed TOML file that remembers where every key is.
pub struct Document {
    path: PathBuf,
    source: String,
    values: toml::Table,
    spans: toml_edit::ImDocument<String>,
}

impl std::fmt::Debug for Document {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Document").field("path", &self.path).finish_non_exhaustive()
    }
}

impl Document {
    /// Reads and parses a file.
    pub fn load(path: &Path) -> Result<Arc<Document>, ConfigError> {
        let source = std::fs::read_to_string(path)
            .map_err(|error| ConfigError::Io { path: path.to_owned(), error })?;
        Self::parse(path, source)
    }

    /// Parses text; `path` is what error messages call the file.
    pub fn parse(path: &Path, source: String) -> Result<Arc<Document>, ConfigError> {
        let values: toml::Table = toml::from_str(&source).map_err(|e| ConfigError::Syntax {
            location: location_in(path, &source, e.span().map_or(0, |s| s.start)),
            message: e.message().to_owned(),
        })?;
        let spans = toml_edit::ImDocument::parse(source.clone()).map_err(|e| ConfigError::Syntax {
            location: location_in(path, &source, e.span().map_or(0, |s| s.start)),
            message: e.message().to_owned(),
        })?;
        Ok(Arc::new(Document { path: path.to_owned(), source, values, spans }))
    }

    /// The file name used in messages.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file's text.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The folder relative paths in this file are resolved against.
    pub fn base_dir(&self) -> PathBuf {
        self.path.parent().map(Path::to_path_buf).unwrap_or_default()
    }

    /// The whole file as a section.
    pub fn root(self: &Arc<Self>) -> Section {
        Section { doc: Arc::clone(self), prefix: Vec::new(), table: self.values.clone() }
    }

    fn locate(&self, steps: &[Step]) -> Location {
        let offset = self.span_of(steps).map_or(0, |s| s.start);
        location_in(&self.path, &self.source, offset)
    }

    /// Span of the deepest key (or value) of `steps` that exists in the file.
    fn span_of(&self, steps: &[Step]) -> Option<Range<usize>> {
        let mut best = None;
        let mut item = Node::Item(self.spans.as_item());
        for step in steps {
            let (key_span, next) = match (&item, step) {
                (Node::Item(it), Step::Key(k)) => match it.as_table_like() {
                    Some(t) => match t.get_key_value(k) {
                        Some((key, v)) => (key.span(), Some(Node::Item(v))),
                        None => (None, None),
                    },
                    None => (None, None),
                },
                (Node::Item(toml_edit::Item::ArrayOfTables(a)), Step::Index(i)) => match a.get(*i) {
                    Some(t) => (t.span(), Some(Node::Table(t))),
                    None => (None, None),
                },
                (Node::Item(toml_edit::Item::Value(toml_edit::Value::Array(a))), Step::Index(i)) => {
                    match a.get(*i) {
                        Some(v) => (v.span(), Some(Node::Value(v))),
                        None => (None, None),
                    }
                }
                (Node::Table(t), Step::Key(k)) => match t.get_key_value(k) {
                    Some((key, v)) => (key.span(), Some(Node::Item(v))),
                    None => (None, None),
                },
                (Node::Value(toml_edit::Value::InlineTable(t)), Step::Key(k)) => match t.get_key_value(k) {
                    Some((key, v)) => (key.span(), Some(Node::Item(v))),
                    None => (None, None),
                },
                (Node::Value(toml_edit::Value::Array(a)), Step::Index(i)) => match a.get(*i) {
                    Some(v) => (v.span(), Some(Node::Value(v))),
                    None => (None, None),
                },
                _ => (None, None),
            };
            if key_span.is_some() {
                best = key_span;
            } else if let Some(n) = &next {
                best = n.span().or(best);
            }
            match next {
                Some(n) => item = n,
                None => break,
            }
        }
        best
    }
}

enum Node<'a> {
    Item(&'a toml_edit::Item),
    Table(&'a toml_edit::Table),
    Value(&'a toml_edit::Value),
}

impl Node<'_> {
    fn span(&self) -> Option<Range<usize>> {
        match self {
            Node::Item(i) => i.span(),
            Node::Table(t) => t.span(),
            Node::Value(v) => v.span(),
        }
    }
}

fn location_in(path: &Path, source: &str, offset: usize) -> Location {
    let offset = offset.min(source.len());
    let before = &source[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(before.len(), |nl| before.len() - nl - 1) + 1;
    Location { path: path.to_owned(), line, column }
}

/// A table inside a [`Document`], with the key path that leads to it.
#[derive(Clone, Debug)]
pub struct Section {
    doc: Arc<Document>,
    prefix: Vec<Step>,
    table: toml::Table,
}

impl Section {
    /// The document this section belongs to.
    pub fn document(&self) -> &Arc<Document> {
        &self.doc
    }

    /// The raw values of this table.
    pub fn table(&self) -> &toml::Table {
        &self.table
    }

    /// Dotted name of this section (`""` for the root).
    pub fn name(&self) -> String {
        dotted(&self.prefix)
    }

    /// The sub-table at `key`, if it exists and is a table.
    pub fn subsection(&self, key: &str) -> Option<Section> {
        let table = self.table.get(key)?.as_table()?.clone();
        let mut prefix = self.prefix.clone();
        prefix.push(Step::Key(key.to_owned()));
        Some(Section { doc: Arc::clone(&self.doc), prefix, table })
    }

    /// The same section with `keys` removed from its values (their positions are kept).
    pub fn without(&self, keys: &[&str]) -> Section {
        let mut s = self.clone();
        for k in keys {
            s.table.remove(*k);
        }
        s
    }

    /// The same section (same positions) holding other values.
    pub fn with_table(&self, table: toml::Table) -> Section {
        Section { doc: Arc::clone(&self.doc), prefix: self.prefix.clone(), table }
    }

    /// The same section with one value replaced or added (for overrides from code or the CLI;
    /// errors about it point at the section).
    pub fn with_value(&self, key: &str, value: toml::Value) -> Section {
        let mut s = self.clone();
        s.table.insert(key.to_owned(), value);
        s
    }

    /// Deserializes this table into `T`; errors name the file, line and dotted key.
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, ConfigError> {
        let value = toml::Value::Table(self.table.clone());
        serde_path_to_error::deserialize(value).map_err(|e| {
            let mut steps = self.prefix.clone();
            for seg in e.path().iter() {
                match seg {
                    serde_path_to_error::Segment::Seq { index } => steps.push(Step::Index(*index)),
                    serde_path_to_error::Segment::Map { key } => steps.push(Step::Key(key.clone())),
                    serde_path_to_error::Segment::Enum { .. } | serde_path_to_error::Segment::Unknown => {}
                }
            }
            let message = e.into_inner().message().to_owned();
            if let Some(field) = unknown_field_name(&message) {
                if steps.last() != Some(&Step::Key(field.to_owned())) {
                    steps.push(Step::Key(field.to_owned()));
                }
            }
            ConfigError::Key { location: self.doc.locate(&steps), key: dotted(&steps), message }
        })
    }

    /// An error about `key` in this section (`key` may be dotted relative to the section).
    pub fn error(&self, key: &str, message: impl Into<String>) -> ConfigError {
        let steps = self.steps_for(key);
        ConfigError::Key { location: self.doc.locate(&steps), key: dotted(&steps), message: message.into() }
    }

    /// An error about a file that `key` refers to.
    pub fn file_error(&self, key: &str, message: impl Into<String>) -> ConfigError {
        let steps = self.steps_for(key);
        ConfigError::File { location: self.doc.locate(&steps), key: dotted(&steps), message: message.into() }
    }

    /// Where `key` is (or this section, when the key is absent).
    pub fn location_of(&self, key: &str) -> Location {
        self.doc.locate(&self.steps_for(key))
    }

    /// Dotted path of `key` inside this section.
    pub fn key_path(&self, key: &str) -> String {
        dotted(&self.steps_for(key))
    }

    /// Resolves a path written in this file relative to the file's folder.
    pub fn resolve_path(&self, written: &str) -> PathBuf {
        let p = Path::new(written);
        if p.is_absolute() {
            p.to_owned()
        } else {
            self.doc.base_dir().join(p)
        }
    }

    fn steps_for(&self, key: &str) -> Vec<Step> {
        let mut steps = self.prefix.clone();
        steps.extend(key.split('.').filter(|k| !k.is_empty()).map(|k| match k.parse::<usize>() {
            Ok(i) => Step::Index(i),
            Err(_) => Step::Key(k.to_owned()),
        }));
        steps
    }
}

fn unknown_field_name(message: &str) -> Option<&str> {
    let rest = message.strip_prefix("unknown field `")?;
    rest.split('`').next()
}

fn dotted(steps: &[Step]) -> String {
    let mut out = String::new();
    for s in steps {
        match s {
            Step::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Step::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Shape {
        speed_mps: f64,
        #[serde(default)]
        points: Vec<[f64; 2]>,
    }

    fn doc(text: &str) -> Arc<Document> {
        Document::parse(Path::new("test.toml"), text.to_owned()).unwrap()
    }

    #[test]
    fn unknown_key_names_line_and_key() {
        let d = doc("[a]\nspeed_mps = 1.0\n\n[b]\nspeed_mps = 2.0\nspeeed = 3\n");
        let err = d.root().subsection("b").unwrap().parse::<Shape>().unwrap_err();
        let text = err.to_string();
        assert!(text.starts_with("test.toml:6:1: `b.speeed`"), "{text}");
        assert!(text.contains("unknown field"), "{text}");
    }

    #[test]
    fn wrong_type_names_line_and_key() {
        let d = doc("[b]\n\nspeed_mps = \"fast\"\n");
        let err = d.root().subsection("b").unwrap().parse::<Shape>().unwrap_err();
        let text = err.to_string();
        assert!(text.starts_with("test.toml:3:1: `b.speed_mps`"), "{text}");
    }

    #[test]
    fn nested_array_element_is_located() {
        let d = doc("[b]\nspeed_mps = 1.0\npoints = [[0.0, 1.0],\n  [\"x\", 2.0]]\n");
        let err = d.root().subsection("b").unwrap().parse::<Shape>().unwrap_err();
        let text = err.to_string();
        assert!(text.contains("`b.points[1][0]`"), "{text}");
        assert!(text.starts_with("test.toml:4:"), "{text}");
    }

    #[test]
    fn syntax_error_has_line() {
        let err = Document::parse(Path::new("x.toml"), "a = 1\nb = = 2\n".into()).unwrap_err();
        assert!(err.to_string().starts_with("x.toml:2:"), "{err}");
    }

    #[test]
    fn validation_error_points_at_key() {
        let d = doc("[b]\nspeed_mps = -1.0\n");
        let err = d.root().subsection("b").unwrap().error("speed_mps", "must be > 0, got -1");
        assert_eq!(err.to_string(), "test.toml:2:1: `b.speed_mps`: must be > 0, got -1");
    }
}
