//! Checks a plugin library file before the dynamic loader maps it.
//!
//! `dlopen` maps a shared object's segments by the offsets its headers give; a truncated file
//! (an interrupted copy, a full disk) passes `dlopen` and then kills the host with SIGBUS on
//! the first touch of a page past the end of the file. So before loading, the file is parsed
//! as ELF (with the `object` crate) and every segment and section the headers describe must lie
//! within the file.

use std::path::Path;

use object::{Object, ObjectSection, ObjectSegment};

/// `Ok` when `path` is an ELF shared object whose headers, segments and sections all lie within
/// the file; else a message naming the file and what is wrong.
pub fn check_shared_object(path: &Path) -> Result<(), String> {
    let data =
        std::fs::read(path).map_err(|e| format!("cannot read plugin library {}: {e}", path.display()))?;
    let bad = |what: String| {
        format!(
            "{} is not a loadable shared library: {what} (a truncated or damaged file? rebuild or copy it again)",
            path.display()
        )
    };
    let file = object::File::parse(&*data).map_err(|e| bad(format!("its ELF headers do not parse ({e})")))?;
    if file.kind() != object::ObjectKind::Dynamic {
        return Err(bad(format!("it is an ELF {:?} file, not a shared object", file.kind())));
    }
    for (i, segment) in file.segments().enumerate() {
        let (offset, size) = segment.file_range();
        if offset.checked_add(size).is_none_or(|end| end > data.len() as u64) {
            return Err(bad(format!(
                "segment {i} spans bytes {offset}..{} but the file has {} bytes",
                offset.saturating_add(size),
                data.len()
            )));
        }
    }
    for section in file.sections() {
        if let Some((offset, size)) = section.file_range() {
            if offset.checked_add(size).is_none_or(|end| end > data.len() as u64) {
                let name = section.name().unwrap_or("?");
                return Err(bad(format!(
                    "section `{name}` spans bytes {offset}..{} but the file has {} bytes",
                    offset.saturating_add(size),
                    data.len()
                )));
            }
        }
    }
    Ok(())
}
