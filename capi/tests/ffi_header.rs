//! Keeps `include/dsm.h` in sync with the `extern "C"` functions in `capi/src`.
//!
//! The header is hand-written (so every pointer argument carries its shape,
//! index base and storage order in a comment). This test parses both sides
//! and compares, function by function, the name, the return type and the
//! argument names and types (Rust types mapped to their C spelling). It also
//! checks that the `DSM_*` status macros equal `dsm::Status` and that
//! `dsm_status_name` spells them, that every `typedef struct {...}` of the
//! header has the fields (names, types, order) of the `#[repr(C)]` Rust struct
//! of the same name (same fields in the same order under `repr(C)` means the
//! same layout), and that the `DSM_MIN_*`, `DSM_PATH_*` and `DSM_STOP_*` codes
//! equal the Rust constants. Any drift fails here, in `cargo test`.

use std::collections::BTreeMap;
use std::ffi::CStr;
use std::fs;
use std::path::Path;

/// (return type, [(arg name, arg type)]) in normalised C spelling.
type Sig = (String, Vec<(String, String)>);

fn norm(t: &str) -> String {
    t.replace('*', " * ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

fn strip_c_comments(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find("/*") {
        out.push_str(&rest[..i]);
        let j = rest[i..].find("*/").expect("unterminated comment") + i + 2;
        out.push(' ');
        rest = &rest[j..];
    }
    out.push_str(rest);
    out.lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .map(|l| l.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

fn parse_header(text: &str) -> BTreeMap<String, Sig> {
    let code = strip_c_comments(text);
    let mut out = BTreeMap::new();
    for decl in code.split(';') {
        let decl = decl.replace("extern \"C\" {", "").replace('}', "");
        let Some(open) = decl.find('(') else { continue };
        let head = decl[..open].trim();
        if head.starts_with("typedef") || head.is_empty() {
            continue;
        }
        let close = decl.rfind(')').expect("prototype without ')'");
        let (ret, name) = split_last_ident(head);
        let args_text = decl[open + 1..close].trim();
        let args = if args_text == "void" || args_text.is_empty() {
            Vec::new()
        } else {
            args_text
                .split(',')
                .map(|a| {
                    let (t, n) = split_last_ident(a.trim());
                    (n, t)
                })
                .collect()
        };
        out.insert(name, (ret, args));
    }
    out
}

/// Splits `const double *x` into (`const double *`, `x`).
fn split_last_ident(s: &str) -> (String, String) {
    let s = s.trim();
    let k = s
        .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
        .map(|k| k + 1)
        .unwrap_or(0);
    (norm(&s[..k]), s[k..].to_string())
}

fn rust_to_c(t: &str) -> String {
    let t = t.trim();
    if let Some(r) = t.strip_prefix("*const ") {
        return norm(&format!("const {} *", rust_to_c(r)));
    }
    if let Some(r) = t.strip_prefix("*mut ") {
        return norm(&format!("{} *", rust_to_c(r)));
    }
    match t {
        "i32" => "int32_t",
        "i64" => "int64_t",
        "usize" => "size_t",
        "f64" => "double",
        "c_char" => "char",
        "DsmModel" => "DsmModel",
        "DsmProblem" => "DsmProblem",
        "DsmMinOptions" => "DsmMinOptions",
        "DsmMinResult" => "DsmMinResult",
        "DsmPathOptions" => "DsmPathOptions",
        "DsmPathResult" => "DsmPathResult",
        other => panic!("no C spelling for Rust type `{other}`"),
    }
    .to_string()
}

fn parse_rust(text: &str) -> BTreeMap<String, Sig> {
    let mut out = BTreeMap::new();
    let mut rest = text;
    while let Some(i) = rest.find("extern \"C\" fn ") {
        let after = &rest[i + "extern \"C\" fn ".len()..];
        let open = after.find('(').unwrap();
        let name = after[..open].trim().to_string();
        // Arguments end at the matching ')'.
        let mut depth = 0;
        let mut close = 0;
        for (k, c) in after[open..].char_indices() {
            match c {
                '(' => depth += 1,
                ')' => {
                    depth -= 1;
                    if depth == 0 {
                        close = open + k;
                        break;
                    }
                }
                _ => {}
            }
        }
        let args: Vec<(String, String)> = after[open + 1..close]
            .split(',')
            .map(str::trim)
            .filter(|a| !a.is_empty())
            .map(|a| {
                let (n, t) = a.split_once(':').expect("argument without type");
                (n.trim().to_string(), rust_to_c(t))
            })
            .collect();
        let brace = after[close..].find('{').unwrap() + close;
        let ret_text = after[close + 1..brace].trim();
        let ret = match ret_text.strip_prefix("->") {
            Some(r) => rust_to_c(r),
            None => "void".to_string(),
        };
        out.insert(name, (ret, args));
        rest = &after[brace..];
    }
    out
}

/// The repository root (this crate is `capi/` in it).
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

#[test]
fn header_matches_extern_c_functions() {
    let header = parse_header(&fs::read_to_string(root().join("include/dsm.h")).unwrap());
    let mut rust = BTreeMap::new();
    for entry in fs::read_dir(root().join("capi/src")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "rs") {
            rust.extend(parse_rust(&fs::read_to_string(&path).unwrap()));
        }
    }
    assert!(
        rust.len() >= 20,
        "parser found only {} Rust functions",
        rust.len()
    );
    let hn: Vec<_> = header.keys().collect();
    let rn: Vec<_> = rust.keys().collect();
    assert_eq!(
        hn, rn,
        "function names differ between include/dsm.h and capi/src"
    );
    for (name, sig) in &rust {
        assert_eq!(
            &header[name], sig,
            "signature of {name} differs (header vs Rust)"
        );
    }
}

#[test]
fn the_parsers_see_a_real_difference() {
    // The comparison above is only worth something if the parsers notice drift.
    let h = parse_header("int32_t dsm_f(const double *x /* [n] */, size_t n);");
    let r = parse_rust("pub unsafe extern \"C\" fn dsm_f(x: *const f64, n: usize) -> i32 {}");
    assert_eq!(h, r);
    let r2 = parse_rust("pub unsafe extern \"C\" fn dsm_f(x: *mut f64, n: usize) -> i32 {}");
    assert_ne!(h, r2);
    let r3 = parse_rust("pub unsafe extern \"C\" fn dsm_f(y: *const f64, n: usize) -> i32 {}");
    assert_ne!(h, r3);
}

#[test]
fn status_macros_match_the_rust_enum() {
    use dsm::Status::*;
    let text = fs::read_to_string(root().join("include/dsm.h")).unwrap();
    let expected = [
        ("DSM_OK", Ok),
        ("DSM_INVALID_ARGUMENT", InvalidArgument),
        ("DSM_SHAPE_MISMATCH", ShapeMismatch),
        ("DSM_NON_FINITE", NonFinite),
        ("DSM_NOT_INITIALIZED", NotInitialized),
        ("DSM_NULL_POINTER", NullPointer),
        ("DSM_NUMERICAL_FAILURE", NumericalFailure),
        ("DSM_BUFFER_TOO_SMALL", BufferTooSmall),
        ("DSM_OUT_OF_MEMORY", OutOfMemory),
        ("DSM_IO", Io),
        ("DSM_INTERNAL", Internal),
    ];
    for (name, status) in expected {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("#define {name} ")))
            .unwrap_or_else(|| panic!("{name} not defined in dsm.h"));
        let value: i32 = line.split_whitespace().nth(2).unwrap().parse().unwrap();
        assert_eq!(value, status.code(), "{name}");
        // SAFETY: dsm_status_name returns a static NUL-terminated string.
        let spelled = unsafe { CStr::from_ptr(dsm_capi::dsm_status_name(value)) };
        assert_eq!(spelled.to_str().unwrap(), name);
    }
}

/// Field lists `(name, C type)` of every `typedef struct NAME { ... } NAME;` in the header.
fn parse_header_structs(text: &str) -> BTreeMap<String, Vec<(String, String)>> {
    let code = strip_c_comments(text);
    let mut out = BTreeMap::new();
    let mut rest = code.as_str();
    while let Some(i) = rest.find("typedef struct ") {
        let after = &rest[i + "typedef struct ".len()..];
        let (Some(open), Some(semi)) = (after.find('{'), after.find(';')) else {
            break;
        };
        if semi < open {
            // an opaque `typedef struct X X;`
            rest = &after[semi..];
            continue;
        }
        let name = after[..open].trim().to_string();
        let close = after.find('}').expect("struct without '}'");
        let fields = after[open + 1..close]
            .split(';')
            .map(str::trim)
            .filter(|f| !f.is_empty())
            .map(|f| {
                let (t, n) = split_last_ident(f);
                (n, t)
            })
            .collect();
        let tail = &after[close + 1..];
        let end = tail.find(';').unwrap();
        assert_eq!(tail[..end].trim(), name, "typedef name of struct {name}");
        out.insert(name, fields);
        rest = &tail[end..];
    }
    out
}

/// Field lists of every `#[repr(C)]` `pub struct NAME { pub f: T, ... }` in Rust source.
fn parse_rust_structs(text: &str) -> BTreeMap<String, Vec<(String, String)>> {
    let mut out = BTreeMap::new();
    let mut rest = text;
    while let Some(i) = rest.find("#[repr(C)]") {
        let after = &rest[i..];
        let s = after.find("pub struct ").unwrap() + "pub struct ".len();
        let open = after[s..].find('{').unwrap() + s;
        let name = after[s..open].trim().to_string();
        let close = after[open..].find('}').unwrap() + open;
        let fields = after[open + 1..close]
            .lines()
            .map(str::trim)
            .filter(|l| l.starts_with("pub "))
            .map(|l| {
                let l = l.trim_start_matches("pub ").trim_end_matches(',');
                let (n, t) = l.split_once(':').unwrap();
                (n.trim().to_string(), rust_to_c(t))
            })
            .collect();
        out.insert(name, fields);
        rest = &after[close..];
    }
    out
}

/// The files that hold the `#[repr(C)]` structs: the minimizer and path APIs.
fn solver_api_sources() -> String {
    ["capi/src/minimize.rs", "capi/src/path_api.rs"]
        .iter()
        .map(|f| fs::read_to_string(root().join(f)).unwrap())
        .collect()
}

#[test]
fn c_structs_match_repr_c_rust_structs() {
    let header = parse_header_structs(&fs::read_to_string(root().join("include/dsm.h")).unwrap());
    let rust = parse_rust_structs(&solver_api_sources());
    let names: Vec<_> = header.keys().cloned().collect();
    assert_eq!(
        names,
        [
            "DsmMinOptions",
            "DsmMinResult",
            "DsmPathOptions",
            "DsmPathResult"
        ],
        "structs of dsm.h"
    );
    assert_eq!(
        header, rust,
        "struct fields differ between dsm.h and capi/src/minimize.rs, path_api.rs"
    );
    // the parsers notice a difference
    let h = parse_header_structs("typedef struct A { double x; size_t n; } A;");
    let r = parse_rust_structs("#[repr(C)]\npub struct A {\n    pub x: f64,\n    pub n: usize,\n}");
    assert_eq!(h, r);
    let r2 =
        parse_rust_structs("#[repr(C)]\npub struct A {\n    pub n: usize,\n    pub x: f64,\n}");
    assert_ne!(h, r2);
}

fn macro_value(text: &str, name: &str) -> i32 {
    let line = text
        .lines()
        .find(|l| l.starts_with(&format!("#define {name} ")))
        .unwrap_or_else(|| panic!("{name} not defined in dsm.h"));
    line.split_whitespace().nth(2).unwrap().parse().unwrap()
}

#[test]
fn solver_codes_match_the_rust_constants() {
    use dsm::solve::StopReason::*;
    use dsm_capi::*;
    let text = fs::read_to_string(root().join("include/dsm.h")).unwrap();
    for (name, v) in [
        ("DSM_MIN_LBFGS", MIN_LBFGS),
        ("DSM_MIN_CG", MIN_CG),
        ("DSM_MIN_FIRE", MIN_FIRE),
        ("DSM_MIN_NEWTON", MIN_NEWTON),
        ("DSM_PATH_FIRE", PATH_FIRE),
        ("DSM_PATH_LBFGS", PATH_LBFGS),
        ("DSM_PATH_NEWTON", PATH_NEWTON),
        ("DSM_STOP_GRAD_MAX", stop_reason_code(GradientMaxNorm)),
        ("DSM_STOP_GRAD_NORM", stop_reason_code(GradientNorm)),
        ("DSM_STOP_ENERGY_CHANGE", stop_reason_code(EnergyChange)),
        ("DSM_STOP_MAX_ITERATIONS", stop_reason_code(MaxIterations)),
        ("DSM_STOP_MAX_EVALUATIONS", stop_reason_code(MaxEvaluations)),
        (
            "DSM_STOP_LINE_SEARCH_FAILED",
            stop_reason_code(LineSearchFailed),
        ),
        ("DSM_STOP_STAGNATED", stop_reason_code(Stagnated)),
    ] {
        assert_eq!(macro_value(&text, name), v, "{name}");
    }
}

#[test]
fn readme_c_example_is_an_excerpt_of_the_c_test() {
    // The "Solvers through the C ABI" example in docs/README-ffi.md must be the
    // region between the README EXAMPLE markers of tests/c/test_solve.c (which
    // `make linktest` compiles and runs), up to indentation.
    let src = fs::read_to_string(root().join("tests/c/test_solve.c")).unwrap();
    let a = src
        .find("/* BEGIN README EXAMPLE */")
        .expect("BEGIN marker");
    let a = a + src[a..].find('\n').unwrap() + 1;
    let b = src.find("/* END README EXAMPLE */").expect("END marker");
    let excerpt: Vec<&str> = src[a..b].lines().map(str::trim).collect();
    let readme = fs::read_to_string(root().join("docs/README-ffi.md")).unwrap();
    let sec = readme
        .find("## Solvers through the C ABI")
        .expect("README section");
    let start = sec + readme[sec..].find("```c\n").expect("C block") + 5;
    let end = start + readme[start..].find("```").unwrap();
    let block: Vec<&str> = readme[start..end].lines().map(str::trim).collect();
    assert_eq!(
        block,
        excerpt[..excerpt.len() - 1],
        "README example differs from tests/c/test_solve.c"
    );
}
