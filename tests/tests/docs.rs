//! The documents and the comments stand on their own: every relative link
//! of a Markdown file, and every document path cited in a Markdown file or
//! in a comment of the code, the config and the scripts, names a file of
//! this repository; nothing refers to a file outside it. The table checker
//! the integration tests use is tested here too, on good and bad tables.

mod common;

use common::*;
use std::path::{Path, PathBuf};

/// Files a run writes (in its run directory, not in the repository): text
/// may name them without a path.
const RUN_OUTPUTS: [&str; 4] = ["report.md", "bench.md", "jitter.md", "fault.md"];

/// Text that points outside the repository (the pieces are joined so that
/// this file does not cite them itself).
fn outside_markers() -> Vec<String> {
    vec![["..", "/shared"].concat(), ["shared", "/design"].concat(), ["shared", "/tools"].concat(), ["/work", "/"].concat()]
}

/// The repository's files: what git tracks, or (outside a git checkout)
/// every file but the build and run output.
fn repo_files(root: &Path) -> Vec<PathBuf> {
    let git = std::process::Command::new("git").args(["ls-files", "-z"]).current_dir(root).output();
    if let Ok(o) = git {
        if o.status.success() && !o.stdout.is_empty() {
            return o.stdout.split(|b| *b == 0).filter(|p| !p.is_empty()).map(|p| root.join(String::from_utf8_lossy(p).as_ref())).collect();
        }
    }
    fn walk(p: &Path, out: &mut Vec<PathBuf>) {
        let Ok(rd) = std::fs::read_dir(p) else { return };
        for e in rd.flatten() {
            let path = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if path.is_dir() {
                if !matches!(name.as_str(), "target" | "runs" | ".git") {
                    walk(&path, out);
                }
            } else {
                out.push(path);
            }
        }
    }
    let mut v = Vec::new();
    walk(root, &mut v);
    v
}

/// What the checks read of a file: all of a Markdown file; the comments
/// of code, config and scripts (the rest of a line after `//` in Rust, `#`
/// elsewhere). None for other files.
fn checked_text(path: &Path, text: &str) -> Option<String> {
    let name = path.file_name()?.to_string_lossy().into_owned();
    let ext = path.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
    let in_scripts = path.parent().and_then(|p| p.file_name()).is_some_and(|d| d == "scripts" || d == ".ci");
    let marker = match ext.as_str() {
        "md" => return Some(text.to_string()),
        "rs" => "//",
        "toml" => "#",
        _ if in_scripts || name.ends_with(".sh") || name.ends_with(".py") => "#",
        _ => return None,
    };
    Some(text.lines().map(|l| comment_start(l, marker).map(|i| &l[i..]).unwrap_or("")).collect::<Vec<_>>().join("\n"))
}

/// Where the comment of `line` starts: the first `marker` that is not the
/// `//` of a URL (`https://`).
fn comment_start(line: &str, marker: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(i) = line[from..].find(marker).map(|i| from + i) {
        if !(marker == "//" && line[..i].ends_with(':')) {
            return Some(i);
        }
        from = i + marker.len();
    }
    None
}

/// The text with every URL blanked out (a URL is not a repository path).
fn without_urls(text: &str) -> String {
    let mut s = text.to_string();
    for scheme in ["https://", "http://"] {
        while let Some(i) = s.find(scheme) {
            let end = s[i..].find(|c: char| c.is_whitespace() || matches!(c, ')' | '>' | '`' | '"')).map_or(s.len(), |e| i + e);
            s.replace_range(i..end, &" ".repeat(end - i));
        }
    }
    s
}

/// A section cited right after a document path, as in `docs/model.md,
/// "Link geometry"`: the quoted title, its line breaks and comment leaders
/// folded into single spaces.
fn cited_title(after: &str) -> Option<String> {
    let mut rest = after.strip_prefix(',')?;
    loop {
        let trimmed = rest.trim_start();
        let unled = trimmed.trim_start_matches(['/', '!', '#']);
        if unled.len() == rest.len() {
            break;
        }
        rest = unled;
    }
    let rest = rest.strip_prefix('"')?;
    let raw = &rest[..rest.find('"')?];
    let words: Vec<&str> = raw.lines().map(|l| l.trim().trim_start_matches(['/', '!', '#']).trim()).filter(|l| !l.is_empty()).collect();
    Some(words.join(" "))
}

/// Every document path cited in `text`: a word ending in `.md` made of
/// path characters, such as `docs/model.md`, with the section title cited
/// after it, if any.
fn cited_md_paths(text: &str) -> Vec<(String, Option<String>)> {
    let text = without_urls(text);
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = text[from..].find(".md").map(|i| from + i) {
        from = i + 3;
        if b.get(i + 3).is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_') {
            continue;
        }
        let mut s = i;
        while s > 0 && (b[s - 1].is_ascii_alphanumeric() || matches!(b[s - 1], b'_' | b'-' | b'.' | b'/')) {
            s -= 1;
        }
        if s < i {
            out.push((text[s..i + 3].to_string(), cited_title(&text[i + 3..])));
        }
    }
    out
}

/// Every inline link target in Markdown `text` (`[text](target)`,
/// `![alt](target)`), without a title.
fn md_links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = text[from..].find("](").map(|i| from + i) {
        let rest = &text[i + 2..];
        from = i + 2;
        let Some(end) = rest.find(')') else { continue };
        let target = rest[..end].split_whitespace().next().unwrap_or("").trim_matches(|c| c == '<' || c == '>');
        out.push(target.to_string());
    }
    out
}

/// GitHub's anchor of a heading: lower case, spaces to `-`, punctuation
/// other than `-` and `_` dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The headings of Markdown `md`, as written (code blocks left out).
fn headings(md: &str) -> Vec<String> {
    let mut in_code = false;
    let mut v = Vec::new();
    for l in md.lines() {
        if l.trim_start().starts_with("```") {
            in_code = !in_code;
        }
        if !in_code && l.starts_with('#') {
            v.push(l.trim_start_matches('#').trim().to_string());
        }
    }
    v
}

/// The anchors of Markdown `md`'s headings.
fn anchors(md: &str) -> Vec<String> {
    headings(md).iter().map(|h| slug(h)).collect()
}

/// `target` of a reference in `from` (a file of the repository at `root`)
/// as a file inside the repository, or why not.
fn resolve(root: &Path, from: &Path, target: &str, cited: bool) -> Result<PathBuf, String> {
    if Path::new(target).is_absolute() {
        return Err(format!("`{target}` is outside the repository"));
    }
    let base = from.parent().unwrap_or(root);
    // A cited path is read from the repository's root first (`docs/model.md`
    // in a crate's comment), then from the citing file's folder.
    let mut tries = Vec::new();
    if cited && !target.starts_with("../") && !target.starts_with("./") {
        tries.push(root.join(target));
    }
    tries.push(base.join(target));
    for t in &tries {
        if let Ok(c) = t.canonicalize() {
            let root = root.canonicalize().map_err(|e| e.to_string())?;
            return if c.starts_with(&root) { Ok(c) } else { Err(format!("`{target}` is outside the repository")) };
        }
    }
    Err(format!("`{target}` does not exist"))
}

/// Every problem of the references in `files` (paths inside `root`).
fn check(root: &Path, files: &[PathBuf]) -> Vec<String> {
    let mut problems = Vec::new();
    for f in files {
        let Ok(text) = std::fs::read_to_string(f) else { continue };
        let Some(checked) = checked_text(f, &text) else { continue };
        let rel = f.strip_prefix(root).unwrap_or(f).display().to_string();
        for m in outside_markers() {
            for (n, line) in checked.lines().enumerate() {
                if line.contains(&m) {
                    problems.push(format!("{rel}:{}: refers outside the repository ({m}): {}", n + 1, line.trim()));
                }
            }
        }
        for (p, title) in cited_md_paths(&checked) {
            if RUN_OUTPUTS.contains(&p.as_str()) {
                continue;
            }
            match resolve(root, f, &p, true) {
                Err(e) => problems.push(format!("{rel}: cites {e}")),
                Ok(doc) => {
                    // A cited section: a heading of the document starts with its title.
                    if let Some(t) = title {
                        let md = std::fs::read_to_string(&doc).unwrap_or_default();
                        if !headings(&md).iter().any(|h| h.to_lowercase().starts_with(&t.to_lowercase())) {
                            problems.push(format!("{rel}: cites `{p}`, \"{t}\": no such section"));
                        }
                    }
                }
            }
        }
        if f.extension().is_some_and(|e| e == "md") {
            for target in md_links(&text) {
                if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                    continue;
                }
                let (path, anchor) = target.split_once('#').map_or((target.as_str(), None), |(p, a)| (p, Some(a)));
                let file = if path.is_empty() { Ok(f.clone()) } else { resolve(root, f, path, false) };
                match file {
                    Err(e) => problems.push(format!("{rel}: links to {e}")),
                    Ok(file) => {
                        if let Some(a) = anchor.filter(|_| file.extension().is_some_and(|e| e == "md")) {
                            let md = std::fs::read_to_string(&file).unwrap_or_default();
                            if !anchors(&md).iter().any(|h| h == a) {
                                problems.push(format!("{rel}: links to `{target}`: no heading with the anchor `#{a}`"));
                            }
                        }
                    }
                }
            }
        }
    }
    problems
}

#[test]
fn every_link_and_cited_document_resolves_inside_the_repository() {
    let root = workspace();
    let files = repo_files(&root);
    assert!(files.iter().any(|f| f.ends_with("README.md")), "no README.md among {} files", files.len());
    let problems = check(&root, &files);
    assert!(problems.is_empty(), "{} broken references:\n{}", problems.len(), problems.join("\n"));
}

#[test]
fn the_link_checker_finds_broken_links_and_outside_references() {
    let dir = TempDir::new("docs-check");
    let root = dir.path().join("repo");
    std::fs::create_dir_all(root.join("docs")).unwrap();
    std::fs::create_dir_all(root.join("src")).unwrap();
    std::fs::write(dir.path().join("beside.md"), "# Beside the repository\n").unwrap();
    let missing = ["docs/", "gone", ".md"].concat();
    let shared = ["..", "/shared/design/model", ".md"].concat();
    let files = [
        (
            "README.md",
            format!("# Top\n\nSee [the model](docs/model.md#equations), [gone]({missing}), [beside](../beside.md), [ok](#top).\nAs {shared} says.\n"),
        ),
        (
            "docs/model.md",
            "# The model\n\n## Equations\n\nBack to [the README](../README.md#nowhere); a [site](https://example.org/x.md).\n".to_string(),
        ),
        (
            "src/lib.rs",
            format!(
                "//! The plant (docs/model.md, eq. 8); see {missing}.\nfn f() {{}} // a report.md is written per run\nconst U: &str = \"https://example.org/y.md\";\n\
                 /// As docs/model.md, \"The\n/// model\" says, and docs/model.md, \"Tires\" does not.\n"
            ),
        ),
    ];
    let mut paths = Vec::new();
    for (p, text) in &files {
        std::fs::write(root.join(p), text).unwrap();
        paths.push(root.join(p));
    }
    let problems = check(&root, &paths);
    let has = |what: &str| problems.iter().any(|p| p.contains(what));
    assert!(has("README.md: links to `docs/gone.md` does not exist"), "{problems:#?}");
    assert!(has("README.md: links to `../beside.md` is outside the repository"), "{problems:#?}");
    assert!(has("README.md:4: refers outside the repository"), "{problems:#?}");
    assert!(has("docs/model.md: links to `../README.md#nowhere`: no heading"), "{problems:#?}");
    assert!(has("src/lib.rs: cites `docs/gone.md` does not exist"), "{problems:#?}");
    assert!(has("src/lib.rs: cites `docs/model.md`, \"Tires\": no such section"), "{problems:#?}");
    assert!(!has("\"The model\""), "a title over two comment lines: {problems:#?}");
    // What resolves is not reported: the anchors #equations and #top, the
    // cited docs/model.md, a URL, a run's output file.
    for fine in ["#equations", "#top", "`docs/model.md` does not exist", "example.org", "report.md"] {
        assert!(!has(fine), "{fine}: {problems:#?}");
    }
    // Mended, nothing is reported.
    std::fs::write(root.join("docs/gone.md"), "# Gone\n").unwrap();
    std::fs::write(root.join("README.md"), "# Top\n\n[the model](docs/model.md#equations), [back](docs/gone.md).\n").unwrap();
    std::fs::write(root.join("docs/model.md"), "# The model\n\n## Equations\n\n## Tires\n\n[Top](../README.md#top)\n").unwrap();
    assert_eq!(check(&root, &paths), Vec::<String>::new());
}

#[test]
fn the_table_checker_counts_every_row_against_its_header() {
    let good = "text\n\n| | passive | savgs |\n|---|---|---|\n| power peak (W) | - | 1746 |\n| max \\|E_err\\| (J) | 1.00e-9 | 0.500 |\n\nmore\n";
    let t = md_tables(good).unwrap();
    assert_eq!(t.len(), 1);
    assert_eq!(t[0].rows[1], ["max \\|E_err\\| (J)", "1.00e-9", "0.500"]);
    assert_eq!(passive_power_cells(&t), Ok(1));
    // Bare pipes in a cell split it: two columns too many.
    let bare = good.replace("\\|", "|");
    assert!(md_tables(&bare).unwrap_err().contains("5 cells under a header of 3"), "{:?}", md_tables(&bare));
    let short = "| a | b |\n|---|---|\n| not run |\n";
    assert!(md_tables(short).unwrap_err().contains("line 3: 1 cells under a header of 2"));
    let no_sep = "| a | b |\n| 1 | 2 |\n";
    assert!(md_tables(no_sep).unwrap_err().contains("not a separator"));
    let zero = good.replace("| - | 1746 |", "| 0.0000 | 1746 |");
    assert!(passive_power_cells(&md_tables(&zero).unwrap()).unwrap_err().contains("passive power peak (W): `0.0000`"));
}
