//! The rooms of the crate and what each may import, as docs/ARCHITECTURE.md's table says (issue 8,
//! issue 20). This test reads that table, then every source file of each room, and fails when a
//! file mentions a name its row forbids, so the table and the code cannot drift apart: change one
//! and the other must follow. Code after a file's first `#[cfg(test)]` is a file's own tests and
//! is not read.
//!
//! The table's cells are read as: a room is the backticked names in its first cell (`qbaf` is
//! `src/qbaf`, a name with a `/` or `.rs` is a path from the crate root); its forbidden names are
//! the backticked names of the last cell, `crate::{a, b}` standing for `crate::a` and `crate::b`,
//! and `` `name` outside `path` `` allowing the name in that one file.

use std::fs;
use std::path::{Path, PathBuf};

/// One row of the table.
#[derive(Debug)]
struct Room {
    name: String,
    paths: Vec<String>,
    /// (name, the one file allowed to mention it)
    forbidden: Vec<(String, Option<String>)>,
}

/// The backticked spans of a cell, in order.
fn ticks(cell: &str) -> Vec<String> {
    cell.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, s)| s.to_string())
        .collect()
}

/// `crate::{a, b}` → `crate::a`, `crate::b`.
fn expand(name: &str) -> Vec<String> {
    match name.split_once("::{") {
        Some((head, rest)) => rest
            .trim_end_matches('}')
            .split(',')
            .map(|p| format!("{head}::{}", p.trim()))
            .collect(),
        None => vec![name.to_string()],
    }
}

/// The rooms of the table under "What each room may import".
fn rooms(architecture: &str) -> Vec<Room> {
    let start = architecture
        .find("What each room may import")
        .expect("ARCHITECTURE.md has the import table");
    let mut out = Vec::new();
    for line in architecture[start..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
    {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let (first, last) = (cells[0], cells[cells.len() - 1]);
        let paths = ticks(first)
            .into_iter()
            .map(|n| {
                if n.contains('/') || n.ends_with(".rs") {
                    n.trim_start_matches("src/").to_string()
                } else {
                    n
                }
            })
            .map(|n| format!("src/{n}"))
            .collect();
        let mut forbidden = Vec::new();
        for item in last.split(", `").map(|i| {
            if i.starts_with('`') {
                i.to_string()
            } else {
                format!("`{i}")
            }
        }) {
            let t = ticks(&item);
            let Some(name) = t.first() else { continue };
            let allowed = item
                .contains("` outside `")
                .then(|| t.get(1).map(|p| p.trim_start_matches("src/").to_string()))
                .flatten()
                .map(|p| format!("src/{p}"));
            for n in expand(name) {
                forbidden.push((n, allowed.clone()));
            }
        }
        out.push(Room {
            name: first.to_string(),
            paths,
            forbidden,
        });
    }
    out
}

/// Every `.rs` file at or below `path`, sorted.
fn rust_files(path: &Path) -> Vec<PathBuf> {
    if path.is_file() {
        return vec![path.to_path_buf()];
    }
    let mut out = Vec::new();
    let mut todo = vec![path.to_path_buf()];
    while let Some(d) = todo.pop() {
        let entries =
            fs::read_dir(&d).unwrap_or_else(|e| panic!("cannot read {}: {e}", d.display()));
        for entry in entries {
            let p = entry.expect("directory entry").path();
            if p.is_dir() {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Whether `line` names `name` as a whole path (not `crate::apis` for `crate::api`).
fn mentions(line: &str, name: &str) -> bool {
    let alt = name.replacen("crate::", "mupqbaf::", 1);
    [name, alt.as_str()].iter().any(|n| {
        line.match_indices(n).any(|(i, _)| {
            let before = line[..i].chars().next_back();
            let after = line[i + n.len()..].chars().next();
            let word = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
            !word(before) && !word(after)
        })
    })
}

/// `(file, line, name)` of every forbidden mention in the rooms below `root`.
fn violations(root: &Path, rooms: &[Room]) -> Vec<(String, usize, String)> {
    let mut found = Vec::new();
    for room in rooms {
        for path in &room.paths {
            for file in rust_files(&root.join(path)) {
                let shown = file
                    .strip_prefix(root)
                    .unwrap_or(&file)
                    .display()
                    .to_string();
                let text = fs::read_to_string(&file)
                    .unwrap_or_else(|e| panic!("cannot read {}: {e}", file.display()));
                let code = text.split("#[cfg(test)]").next().unwrap_or("");
                for (i, line) in code.lines().enumerate() {
                    if line.trim_start().starts_with("//") {
                        continue;
                    }
                    for (name, allowed) in &room.forbidden {
                        if allowed.as_deref() == Some(shown.as_str()) {
                            continue;
                        }
                        if mentions(line, name) {
                            found.push((shown.clone(), i + 1, name.clone()));
                        }
                    }
                }
            }
        }
    }
    found
}

fn table() -> Vec<Room> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = fs::read_to_string(root.join("docs/ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    rooms(&text)
}

#[test]
fn every_room_imports_only_what_architecture_md_allows() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rooms = table();
    // The table covers every top-level room of src/ (a new folder needs a row).
    let covered: Vec<String> = rooms.iter().flat_map(|r| r.paths.clone()).collect();
    for entry in fs::read_dir(root.join("src")).expect("src") {
        let p = entry.expect("entry").path();
        let rel = format!("src/{}", p.file_name().expect("a name").to_string_lossy());
        if rel == "src/lib.rs" {
            continue;
        }
        assert!(
            covered.iter().any(|c| c == &rel),
            "{rel} has no row in ARCHITECTURE.md's import table"
        );
    }
    let files: usize = covered
        .iter()
        .map(|p| rust_files(&root.join(p)).len())
        .sum();
    assert!(
        files >= 80,
        "only {files} files found: is the table read right?"
    );
    let found = violations(root, &rooms);
    assert!(
        found.is_empty(),
        "files mention what their room may not import (docs/ARCHITECTURE.md):\n{}",
        found
            .iter()
            .map(|(f, l, n)| format!("  {f}:{l}: {n}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn the_table_is_read_as_written() {
    let rooms = table();
    let room = |name: &str| {
        rooms
            .iter()
            .find(|r| r.name.contains(name))
            .unwrap_or_else(|| panic!("no row for {name}: {rooms:?}"))
    };
    let core = room("`qbaf`");
    assert!(core.paths.contains(&"src/picture".to_string()), "{core:?}");
    assert!(
        core.forbidden.iter().any(|(n, _)| n == "crate::app"),
        "{core:?}"
    );
    let app = room("`app`");
    assert!(app.forbidden.iter().any(|(n, _)| n == "StatusCode"));
    assert!(app.forbidden.iter().any(|(n, _)| n == "crate::api"));
    let http = room("`http`");
    assert!(
        http.forbidden
            .iter()
            .any(|(n, a)| n == "crate::store" && a.as_deref() == Some("src/http/mod.rs")),
        "{http:?}"
    );
}

/// The check itself: it finds a forbidden name where there is one, honours an allowed file, and
/// does not mistake a longer name for it.
#[test]
fn the_check_finds_what_it_looks_for() {
    let dir = std::env::temp_dir().join(format!("mupqbaf-layering-{}", std::process::id()));
    for d in ["src/mup/nested", "src/http", "src/app"] {
        fs::create_dir_all(dir.join(d)).expect("temp dir");
    }
    fs::write(dir.join("src/mup/fine.rs"), "use crate::mup::Topology;\n").expect("write");
    fs::write(dir.join("src/mup/nested/bad.rs"), "use crate::api::dto;\n").expect("write");
    fs::write(dir.join("src/http/mod.rs"), "use crate::store::open;\n").expect("write");
    fs::write(dir.join("src/http/x.rs"), "use crate::store::open;\n").expect("write");
    fs::write(
        dir.join("src/app/a.rs"),
        "use crate::apis::x;\n// crate::api in a comment\nfn f() -> StatusCode {}\n#[cfg(test)]\nuse crate::api::y;\n",
    )
    .expect("write");
    let text = "What each room may import\n\n| room | may | must not |\n| --- | --- | --- |\n\
        | core (`mup`) | std | `crate::{api, app}` |\n\
        | `app` | core | `StatusCode`, `crate::api` |\n\
        | `http` | all | `sqlx`, `crate::store` outside `src/http/mod.rs` |\n";
    let found = violations(&dir, &rooms(text));
    fs::remove_dir_all(&dir).expect("clean up");
    assert_eq!(
        found,
        vec![
            ("src/mup/nested/bad.rs".into(), 1, "crate::api".into()),
            ("src/app/a.rs".into(), 3, "StatusCode".into()),
            ("src/http/x.rs".into(), 1, "crate::store".into()),
        ]
    );
}
