//! The expansion cache (`src/expansion.rs`): a declaration that expanded before
//! expands from its entry, without the bridge, to the same source; an entry is used
//! only while everything that made it is unchanged.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use proc_macro2::{Delimiter, Group, TokenStream, TokenTree};
use vsc_codegen::{Expansion, Settings};

/// The paper's Example, eq. (52)-(54).
const PAPER_PLANT: &str = "
    pub struct PaperPlant {
        coordinates: [q1, q2],
        velocities: [dq1, dq2],
        parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
        inertia: [[alpha, 0.0], [0.0, beta]],
        bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
        constraint: [q1 - q2.powi(2)],
        tangent: [q2],
    }";

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("expansion-cache")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The environment's settings (its CasADi), with the cache in `cache_dir`.
fn settings(cache_dir: &Path) -> Settings {
    let mut settings = Settings::from_env();
    settings.cache_dir = cache_dir.to_path_buf();
    settings
}

/// Settings under which the bridge cannot run at all: only a cached expansion can
/// succeed.
fn without_python(cache_dir: &Path) -> Settings {
    let mut settings = settings(cache_dir);
    settings.python = Some(PathBuf::from("/nonexistent/python3"));
    settings.offline = true;
    settings
}

fn tokens(source: &str) -> TokenStream {
    TokenStream::from_str(source).expect("the declaration lexes")
}

/// The expansion's source; it must be cached source, not tokens.
fn source(expansion: Expansion) -> String {
    match expansion {
        Expansion::Source(source) => source,
        Expansion::Tokens(tokens) => panic!("expected cached source, got tokens: {tokens}"),
    }
}

/// The files of the expansion cache in `cache_dir`.
fn entries(cache_dir: &Path) -> Vec<PathBuf> {
    match std::fs::read_dir(cache_dir.join("expansions")) {
        Ok(dir) => dir.map(|entry| entry.unwrap().path()).collect(),
        Err(_) => Vec::new(),
    }
}

#[test]
fn a_second_expansion_comes_from_the_cache_without_the_bridge() {
    let dir = scratch("hit");
    let first = source(vsc_codegen::expand_with(
        tokens(PAPER_PLANT),
        &settings(&dir),
    ));
    assert!(first.contains("fn transformed_bias"), "{first}");
    assert_eq!(entries(&dir).len(), 1);
    // Without the derivation cache and without Python, only the expansion cache can
    // give the code.
    std::fs::remove_dir_all(dir.join("derivations")).unwrap();
    let second = source(vsc_codegen::expand_with(
        tokens(PAPER_PLANT),
        &without_python(&dir),
    ));
    assert_eq!(first, second);
    // The source lexes back to the tokens the emitter wrote.
    let emitted = vsc_codegen::generate(
        &vsc_codegen::parse(tokens(PAPER_PLANT)).unwrap(),
        &settings(&dir),
    )
    .unwrap();
    assert!(second.starts_with(&emitted.to_string()), "{second}");
}

#[test]
fn another_declaration_or_budget_misses() {
    let dir = scratch("miss");
    vsc_codegen::expand_with(tokens(PAPER_PLANT), &settings(&dir));
    std::fs::remove_dir_all(dir.join("derivations")).unwrap();
    // One constant changed: not the cached plant, so the bridge is needed and fails.
    let edited = PAPER_PLANT.replace("80.0", "81.0");
    let expansion = vsc_codegen::expand_with(tokens(&edited), &without_python(&dir));
    assert!(
        expansion.to_string().contains("compile_error"),
        "{expansion}"
    );
    // A different instruction budget decides anew whether the plant may expand.
    let mut tight = without_python(&dir);
    tight.max_operations = 10;
    let expansion = vsc_codegen::expand_with(tokens(PAPER_PLANT), &tight);
    assert!(
        expansion.to_string().contains("compile_error"),
        "{expansion}"
    );
}

#[test]
fn errors_are_not_cached() {
    let dir = scratch("errors");
    let wrong = PAPER_PLANT.replace("tangent: [q2],", "tangent: [q2, q1],");
    let expansion = vsc_codegen::expand_with(tokens(&wrong), &settings(&dir));
    assert!(
        expansion.to_string().contains("compile_error"),
        "{expansion}"
    );
    assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
}

#[test]
fn a_corrupt_entry_is_discarded_and_expanded_again() {
    let dir = scratch("corrupt");
    let first = source(vsc_codegen::expand_with(
        tokens(PAPER_PLANT),
        &settings(&dir),
    ));
    let [entry] = entries(&dir).try_into().unwrap();
    // A constant edited in place: the text is still Rust, the checksum does not match.
    let text = std::fs::read_to_string(&entry).unwrap();
    assert!(text.contains("80.0"));
    std::fs::write(&entry, text.replacen("80.0", "81.0", 1)).unwrap();
    let again = source(vsc_codegen::expand_with(
        tokens(PAPER_PLANT),
        &settings(&dir),
    ));
    assert_eq!(first, again);
    assert_eq!(std::fs::read_to_string(&entry).unwrap(), text);
}

/// `tokens` with every identifier `FRAGMENT` replaced by `fragment`.
fn substitute(tokens: TokenStream, fragment: &TokenTree) -> TokenStream {
    tokens
        .into_iter()
        .map(|tree| match tree {
            TokenTree::Ident(ident) if ident == "FRAGMENT" => fragment.clone(),
            TokenTree::Group(group) => {
                let mut substituted =
                    Group::new(group.delimiter(), substitute(group.stream(), fragment));
                substituted.set_span(group.span());
                TokenTree::Group(substituted)
            }
            other => other,
        })
        .collect()
}

#[test]
fn a_declaration_with_an_invisible_group_is_not_cached() {
    // `macro_rules! m { ($e:expr) => { plant! { ... bias: [$e * q2, ...] } } }` with
    // `$e = 10.0 * q1 + q2` hands the macro an invisible group, which prints as
    // `10.0 * q1 + q2 * q2`, like a declaration of another bias.
    let dir = scratch("invisible");
    let fragment = TokenTree::Group(Group::new(Delimiter::None, tokens("10.0 * q1 + q2")));
    let declaration = substitute(
        tokens(&PAPER_PLANT.replace("10.0 * q1 * q2", "FRAGMENT * q2")),
        &fragment,
    );
    assert!(
        declaration.to_string().contains("10.0 * q1 + q2 * q2"),
        "{declaration}"
    );
    let Expansion::Tokens(code) = vsc_codegen::expand_with(declaration, &settings(&dir)) else {
        panic!("a declaration with an invisible group must not come from the cache");
    };
    assert!(!code.to_string().contains("compile_error"), "{code}");
    assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
}

#[test]
fn an_edited_urdf_misses() {
    let dir = scratch("urdf");
    let urdf = dir.join("planar3.urdf");
    let original = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/urdf/planar3.urdf");
    std::fs::copy(original, &urdf).unwrap();
    let declaration = format!(
        "pub struct Planar3 {{ urdf: {:?}, constraint: [tool.z + 0.5, tool.r02], }}",
        urdf.display().to_string()
    );
    let first = source(vsc_codegen::expand_with(
        tokens(&declaration),
        &settings(&dir),
    ));
    assert!(first.starts_with("// vsc-file "), "{}", &first[..200]);
    std::fs::remove_dir_all(dir.join("derivations")).unwrap();
    // Unchanged: a hit.
    let hit = source(vsc_codegen::expand_with(
        tokens(&declaration),
        &without_python(&dir),
    ));
    assert_eq!(first, hit);
    // One mass changed: the entry no longer applies, so the bridge is needed.
    let text = std::fs::read_to_string(&urdf).unwrap();
    let edited = text.replacen("<mass value=\"", "<mass value=\"1", 1);
    assert_ne!(text, edited);
    std::fs::write(&urdf, edited).unwrap();
    let expansion = vsc_codegen::expand_with(tokens(&declaration), &without_python(&dir));
    assert!(
        expansion.to_string().contains("compile_error"),
        "{expansion}"
    );
}

#[cfg(unix)]
#[test]
fn a_urdf_link_pointed_at_another_file_misses() {
    let dir = scratch("urdf-link");
    let original = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/urdf/planar3.urdf");
    let text = std::fs::read_to_string(original).unwrap();
    let (first, second) = (dir.join("first.urdf"), dir.join("second.urdf"));
    std::fs::write(&first, &text).unwrap();
    std::fs::write(
        &second,
        text.replacen("<mass value=\"", "<mass value=\"1", 1),
    )
    .unwrap();
    let link = dir.join("robot.urdf");
    std::os::unix::fs::symlink(&first, &link).unwrap();
    let declaration = format!(
        "pub struct Planar3 {{ urdf: {:?}, constraint: [tool.z + 0.5, tool.r02], }}",
        link.display().to_string()
    );
    source(vsc_codegen::expand_with(
        tokens(&declaration),
        &settings(&dir),
    ));
    std::fs::remove_dir_all(dir.join("derivations")).unwrap();
    // The link now names the other file: the entry, made from the first, must not be used.
    std::fs::remove_file(&link).unwrap();
    std::os::unix::fs::symlink(&second, &link).unwrap();
    let expansion = vsc_codegen::expand_with(tokens(&declaration), &without_python(&dir));
    assert!(
        expansion.to_string().contains("compile_error"),
        "{expansion}"
    );
}
