//! An owned XML element tree with MJCF `<include>` expanded.
//!
//! MJCF `<include file="..."/>` is replaced by the children of the included file's root
//! element. The file is looked up relative to the including file's folder first, then
//! relative to the main model file's folder (MuJoCo's own rule); both agree for the usual
//! layout of one folder.

use crate::error::HandError;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One XML element with its attributes and child elements (text and comments dropped).
#[derive(Clone, Debug)]
pub(crate) struct Element {
    pub tag: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Element>,
    /// The file this element was written in (after include expansion).
    pub file: Arc<PathBuf>,
    /// 1-based line in `file`.
    pub line: u32,
}

impl Element {
    /// The value of attribute `name`, if present.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// A short description for error messages: `<tag name="x"> (line N)`.
    pub fn describe(&self) -> String {
        match self.attr("name") {
            Some(n) => format!("<{} name=\"{n}\"> (line {})", self.tag, self.line),
            None => format!("<{}> (line {})", self.tag, self.line),
        }
    }

    /// Child elements with tag `tag`.
    pub fn children_named<'a>(&'a self, tag: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.tag == tag)
    }
}

/// Reads `path` and expands its includes.
pub(crate) fn read_tree(path: &Path) -> Result<Element, HandError> {
    let main_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut stack = Vec::new();
    let root = read_file(path, &main_dir, &mut stack)?;
    if root.tag != "mujoco" {
        return Err(HandError::MjcfInvalid {
            path: path.to_path_buf(),
            what: root.describe(),
            message: "the root element of an MJCF file must be <mujoco>".into(),
        });
    }
    Ok(root)
}

fn read_file(path: &Path, main_dir: &Path, stack: &mut Vec<PathBuf>) -> Result<Element, HandError> {
    let text = std::fs::read_to_string(path).map_err(|source| HandError::MjcfRead {
        path: path.to_path_buf(),
        source,
    })?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| HandError::MjcfSyntax {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    stack.push(canonical);
    let file = Arc::new(path.to_path_buf());
    let root = convert(&doc, doc.root_element(), &file, main_dir, stack)?;
    stack.pop();
    Ok(root)
}

fn convert(
    doc: &roxmltree::Document,
    node: roxmltree::Node,
    file: &Arc<PathBuf>,
    main_dir: &Path,
    stack: &mut Vec<PathBuf>,
) -> Result<Element, HandError> {
    let line = doc.text_pos_at(node.range().start).row;
    let mut element = Element {
        tag: node.tag_name().name().to_string(),
        attrs: node
            .attributes()
            .map(|a| (a.name().to_string(), a.value().to_string()))
            .collect(),
        children: Vec::new(),
        file: file.clone(),
        line,
    };
    for child in node.children().filter(|c| c.is_element()) {
        if child.tag_name().name() == "include" {
            let include = convert(doc, child, file, main_dir, stack)?;
            element
                .children
                .extend(expand_include(&include, main_dir, stack)?);
        } else {
            element
                .children
                .push(convert(doc, child, file, main_dir, stack)?);
        }
    }
    Ok(element)
}

fn expand_include(
    include: &Element,
    main_dir: &Path,
    stack: &mut Vec<PathBuf>,
) -> Result<Vec<Element>, HandError> {
    let including = include.file.as_path();
    let Some(name) = include.attr("file") else {
        return Err(HandError::MjcfInvalid {
            path: including.to_path_buf(),
            what: include.describe(),
            message: "<include> needs a `file` attribute".into(),
        });
    };
    let here = including.parent().unwrap_or(Path::new("")).join(name);
    let target = if here.exists() {
        here
    } else {
        main_dir.join(name)
    };
    if !target.exists() {
        return Err(HandError::MjcfRead {
            path: target,
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!(
                    "included from {} line {}",
                    including.display(),
                    include.line
                ),
            ),
        });
    }
    let canonical = target.canonicalize().unwrap_or_else(|_| target.clone());
    if stack.contains(&canonical) {
        return Err(HandError::IncludeCycle {
            path: including.to_path_buf(),
            included: target,
        });
    }
    let root = read_file(&target, main_dir, stack)?;
    if root.tag != "mujoco" {
        return Err(HandError::MjcfInvalid {
            path: target,
            what: root.describe(),
            message: "an included MJCF file must have <mujoco> as its root element".into(),
        });
    }
    Ok(root.children)
}
