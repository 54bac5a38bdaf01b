//! Files a user names: input files are read with a size limit and only when they are regular
//! files (not a device such as /dev/zero, a FIFO or a directory); output files are written
//! atomically (a temporary file beside the target, then a rename), only over regular files,
//! through a symlink to its target; TOML text is checked for nesting its parser could not
//! survive before it is parsed.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use super::error::{CoreError, Result};
use super::limits;

fn file_error(path: &Path, reason: impl Into<String>) -> CoreError {
    CoreError::File {
        path: path.display().to_string(),
        reason: reason.into(),
    }
}

/// What kind of thing `meta` describes, for a refusal.
fn kind(meta: &fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a directory"
    } else if meta.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

/// The text of the regular file `path`, at most [`limits::FILE_BYTES`] bytes of UTF-8.
pub fn read_text(path: &Path) -> Result<String> {
    let meta = fs::metadata(path).map_err(|e| file_error(path, format!("cannot read it: {e}")))?;
    if !meta.is_file() {
        return Err(file_error(
            path,
            format!("it is {}, not a regular file", kind(&meta)),
        ));
    }
    let max = limits::FILE_BYTES.max;
    if meta.len() > max {
        return Err(file_error(
            path,
            format!(
                "it has {} bytes, more than the limit of {max} ({})",
                meta.len(),
                limits::FILE_BYTES.why
            ),
        ));
    }
    let mut bytes = Vec::new();
    fs::File::open(path)
        .and_then(|f| f.take(max + 1).read_to_end(&mut bytes))
        .map_err(|e| file_error(path, format!("cannot read it: {e}")))?;
    if bytes.len() as u64 > max {
        return Err(file_error(
            path,
            format!("it grew past the limit of {max} bytes while being read"),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        file_error(
            path,
            format!(
                "it is not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// Where writing `path` lands: the target of a symlink, refusing what is not (or would not
/// be) a regular file in an existing folder.
pub fn output_target(path: &Path) -> Result<PathBuf> {
    let target = match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => fs::canonicalize(path).map_err(|e| {
            file_error(
                path,
                format!("it is a symlink whose target cannot be reached: {e}"),
            )
        })?,
        _ => path.to_path_buf(),
    };
    match fs::metadata(&target) {
        Ok(m) if m.is_file() => Ok(target),
        Ok(m) => Err(file_error(
            path,
            format!("it is {}; ris-lab writes only regular files", kind(&m)),
        )),
        Err(_) => {
            let dir = target
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            match fs::metadata(dir) {
                Ok(m) if m.is_dir() => Ok(target),
                Ok(_) => Err(file_error(
                    path,
                    format!("{} is not a folder", dir.display()),
                )),
                Err(e) => Err(file_error(
                    path,
                    format!("the folder {} does not exist ({e})", dir.display()),
                )),
            }
        }
    }
}

/// Writes `bytes` to `path` so that readers see either the old file or the whole new one:
/// a temporary file in the same folder, then a rename over the target ([`output_target`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<PathBuf> {
    let target = output_target(path)?;
    let dir = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "export".into());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, &target)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(file_error(path, format!("cannot write it: {e}")));
    }
    Ok(target)
}

/// Refuses TOML text whose arrays and inline tables nest deeper than
/// [`limits::TOML_NESTING`] (the parser is recursive), naming the line.
pub fn check_toml_nesting(text: &str, origin: &str) -> Result<()> {
    let max = limits::TOML_NESTING.max as usize;
    let mut depth = 0usize;
    let mut line = 1usize;
    let mut chars = text.chars().peekable();
    // Whether a `[` at this point opens a table header (line start) rather than an array.
    let mut at_line_start = true;
    while let Some(c) = chars.next() {
        match c {
            '\n' => {
                line += 1;
                at_line_start = true;
                continue;
            }
            '#' => {
                for d in chars.by_ref() {
                    if d == '\n' {
                        line += 1;
                        at_line_start = true;
                        break;
                    }
                }
                continue;
            }
            '"' | '\'' => {
                // Strings (basic with escapes, literal; both also triple-quoted).
                let q = c;
                let triple = chars.peek() == Some(&q) && {
                    let mut look = chars.clone();
                    look.next();
                    look.peek() == Some(&q)
                };
                if triple {
                    chars.next();
                    chars.next();
                }
                let mut run = 0usize;
                while let Some(d) = chars.next() {
                    if d == '\n' {
                        line += 1;
                    }
                    if q == '"' && d == '\\' {
                        chars.next();
                        run = 0;
                        continue;
                    }
                    if d == q {
                        run += 1;
                        if !triple || run == 3 {
                            break;
                        }
                    } else {
                        run = 0;
                        if !triple && d == '\n' {
                            break;
                        }
                    }
                }
            }
            '[' | '{' => {
                if !(c == '[' && at_line_start && depth == 0) {
                    depth += 1;
                    if depth > max {
                        return Err(CoreError::Preset(format!(
                            "{origin}: line {line}: arrays and tables nest deeper than {max} \
                             levels ({})",
                            limits::TOML_NESTING.why
                        )));
                    }
                } else {
                    // A table header: `[name]` or `[[name]]`, skipped to its end.
                    for d in chars.by_ref() {
                        if d == '\n' {
                            line += 1;
                            break;
                        }
                    }
                    at_line_start = true;
                    continue;
                }
            }
            ']' | '}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        if !c.is_whitespace() {
            at_line_start = false;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ris-lab-files-{tag}-{}", std::process::id()));
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn reads_only_regular_files_within_the_limit() {
        let d = dir("read");
        let p = d.join("a.toml");
        fs::write(&p, "x = 1\n").unwrap();
        assert_eq!(read_text(&p).unwrap(), "x = 1\n");
        let e = read_text(&d).unwrap_err().to_string();
        assert!(e.contains("directory"), "{e}");
        #[cfg(unix)]
        {
            let e = read_text(Path::new("/dev/zero")).unwrap_err().to_string();
            assert!(e.contains("device"), "{e}");
        }
        let big = d.join("big.toml");
        let f = fs::File::create(&big).unwrap();
        f.set_len(limits::FILE_BYTES.max + 1).unwrap();
        let e = read_text(&big).unwrap_err().to_string();
        assert!(e.contains("limit"), "{e}");
        fs::write(&p, [0xff, 0xfe]).unwrap();
        assert!(read_text(&p).unwrap_err().to_string().contains("UTF-8"));
        assert!(read_text(&d.join("missing")).is_err());
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn writes_regular_files_atomically_and_nothing_else() {
        let d = dir("write");
        let p = d.join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        let e = write_atomic(&d, b"x").unwrap_err().to_string();
        assert!(e.contains("directory"), "{e}");
        assert!(write_atomic(&d.join("missing/x.png"), b"x").is_err());
        #[cfg(unix)]
        {
            let e = write_atomic(Path::new("/dev/full"), b"x")
                .unwrap_err()
                .to_string();
            assert!(e.contains("device"), "{e}");
            // Through a symlink to its target, which stays a symlink.
            let link = d.join("link.txt");
            std::os::unix::fs::symlink(&p, &link).unwrap();
            write_atomic(&link, b"three").unwrap();
            assert!(
                fs::symlink_metadata(&link)
                    .unwrap()
                    .file_type()
                    .is_symlink()
            );
            assert_eq!(fs::read(&p).unwrap(), b"three");
        }
        let left: Vec<_> = fs::read_dir(&d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(left.is_empty(), "no temporary file is left behind");
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn deep_toml_is_refused_with_its_line() {
        let ok =
            "[[preset]]\nname = \"a\" # [[[[\ndomain = [\"0\", \"[[[[\"]\nx = { a = [1, [2]] }\n";
        assert!(check_toml_nesting(ok, "t").is_ok());
        let deep = format!("a = 1\nb = {}1{}\n", "[".repeat(100), "]".repeat(100));
        let e = check_toml_nesting(&deep, "f.toml").unwrap_err().to_string();
        assert!(e.contains("f.toml") && e.contains("line 2"), "{e}");
        let s = format!("s = \"\"\"{}\"\"\"\n", "[".repeat(100));
        assert!(check_toml_nesting(&s, "t").is_ok());
    }
}
