//! The domain core (`qbaf`, `mup`, `explain`, `analysis`) knows nothing of HTTP, SQL or the layers
//! above it (STYLE.md "The shape of the system"; issue 8). This test reads every source file of the
//! core and fails when one mentions a forbidden name, so a stray import is caught by `cargo test`.

use std::fs;
use std::path::{Path, PathBuf};

/// The core's directories, relative to the crate root.
const CORE: [&str; 5] = [
    "src/qbaf",
    "src/mup",
    "src/explain",
    "src/analysis",
    "src/picture",
];

/// Names the core must not mention: web framework, database, OpenAPI schemas (the wire shapes live
/// in `api::wire`), and the layers above the core.
const FORBIDDEN: [&str; 7] = [
    "axum",
    "sqlx",
    "utoipa",
    "crate::http",
    "crate::api",
    "crate::store",
    "crate::app",
];

/// Every `.rs` file below `dir`, sorted so failures list in a stable order.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        let entries =
            fs::read_dir(&d).unwrap_or_else(|e| panic!("cannot read {}: {e}", d.display()));
        for entry in entries {
            let path = entry.expect("directory entry").path();
            if path.is_dir() {
                todo.push(path);
            } else if path.extension().is_some_and(|x| x == "rs") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// `(file, line number, name)` for every forbidden name among `names` in the core's files.
fn violations(root: &Path, names: &[&str]) -> Vec<(String, usize, String)> {
    let mut found = Vec::new();
    for dir in CORE {
        for file in rust_files(&root.join(dir)) {
            let text = fs::read_to_string(&file)
                .unwrap_or_else(|e| panic!("cannot read {}: {e}", file.display()));
            let shown = file
                .strip_prefix(root)
                .unwrap_or(&file)
                .display()
                .to_string();
            for (i, line) in text.lines().enumerate() {
                for name in names {
                    if line.contains(name) {
                        found.push((shown.clone(), i + 1, name.to_string()));
                    }
                }
            }
        }
    }
    found
}

#[test]
fn the_core_does_not_mention_the_outer_layers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files: usize = CORE.iter().map(|d| rust_files(&root.join(d)).len()).sum();
    // The walk found the core (a renamed directory must not make this test pass vacuously).
    assert!(files >= 20, "only {files} core files found");
    let found = violations(root, &FORBIDDEN);
    assert!(
        found.is_empty(),
        "the domain core mentions outer layers:\n{}",
        found
            .iter()
            .map(|(f, l, n)| format!("  {f}:{l}: {n}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

/// The check itself: it finds a forbidden name where there is one.
#[test]
fn the_check_finds_what_it_looks_for() {
    let dir = std::env::temp_dir().join(format!("mupqbaf-layering-{}", std::process::id()));
    for d in CORE {
        fs::create_dir_all(dir.join(d)).expect("temp dir");
    }
    let core = dir.join("src/mup/nested");
    fs::create_dir_all(&core).expect("temp dir");
    fs::write(dir.join("src/qbaf/fine.rs"), "use crate::qbaf::Topology;\n").expect("write");
    fs::write(core.join("bad.rs"), "use crate::api::dto;\n").expect("write");
    fs::write(
        dir.join("src/explain/schema.rs"),
        "\n#[derive(utoipa::ToSchema)]\n",
    )
    .expect("write");
    let found = violations(&dir, &FORBIDDEN);
    fs::remove_dir_all(&dir).expect("clean up");
    assert_eq!(
        found,
        vec![
            ("src/mup/nested/bad.rs".into(), 1, "crate::api".into()),
            ("src/explain/schema.rs".into(), 2, "utoipa".into())
        ]
    );
}
