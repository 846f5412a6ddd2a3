//! Checks the Fortran link tests' results against the Rust API.
//!
//! The programs in `tests/fortran/` (compiled against the installed tree via
//! pkg-config and run by `make linktest`, once per Fortran compiler) write
//! every `init` argument they passed and, at several points, `x`, `e`, `v` and
//! `h` as their `compev` / `comph` returned them (`es24.16`, so every double
//! round-trips exactly). Here the same models are rebuilt with the Rust API
//! ([`LegacyInput::build`], no C ABI involved, one thread) and the Fortran
//! values are compared with Rust's:
//! - `legacy_shared.txt` (legacy_path.f90): two meshes, energies, gradients
//!   and Hessians to 1e-14 relative;
//! - `name_clash.txt` (the generated name_clash.f90, a legacy program that owns
//!   every name but module dsm's four): energy and gradient to 1e-14;
//! - `threads_{1,unset,2,0}.txt` (threads.f90 under `DSM_NUM_THREADS`): to
//!   1e-14 for one thread; for 2 and all cores to 1e-12 (threaded sums round
//!   differently), and equal to the one-thread run to 1e-12.
//!
//! `make test` (and `make linktest`) run the programs first and then this test
//! with `DSM_LINK_DIR=<dir>` and `DSM_LINK_COMPILERS="gfortran flang-new-19"`
//! (each compiler's files are in `<dir>/fortran-<compiler>/`); with the
//! variables set, a missing or incomplete file fails. In a plain `cargo test`
//! without them the test says it is skipped (there is nothing to compare) and
//! passes.

use dsm::network::LegacyInput;

struct Mesh {
    nnode: i64,
    blist: (Vec<i32>, usize, usize),
    dlist: (Vec<i32>, usize, usize),
    s: Vec<f64>,
    r0: Vec<f64>,
    b: Vec<f64>,
    phi0: Vec<f64>,
    points: Vec<Point>,
}

#[derive(Default)]
struct Point {
    label: String,
    x: Vec<f64>,
    e: f64,
    v: Vec<f64>,
    h: Option<Vec<f64>>,
}

struct Tokens<'a>(std::str::SplitWhitespace<'a>);

impl<'a> Tokens<'a> {
    fn word(&mut self) -> Option<&'a str> {
        self.0.next()
    }
    fn num<T: std::str::FromStr>(&mut self) -> T
    where
        T::Err: std::fmt::Debug,
    {
        // Fortran may print exponents as 1.0E+00 or with a D; both parse after fixing D.
        let w = self.0.next().expect("unexpected end of file");
        w.replace(['D', 'd'], "E").parse().expect(w)
    }
    fn reals(&mut self) -> Vec<f64> {
        let n: usize = self.num();
        (0..n).map(|_| self.num()).collect()
    }
}

fn parse(text: &str) -> Vec<Mesh> {
    let mut t = Tokens(text.split_whitespace());
    let mut meshes: Vec<Mesh> = Vec::new();
    while let Some(w) = t.word() {
        match w {
            "mesh" => meshes.push(Mesh {
                nnode: 0,
                blist: (vec![], 0, 0),
                dlist: (vec![], 0, 0),
                s: vec![],
                r0: vec![],
                b: vec![],
                phi0: vec![],
                points: vec![],
            }),
            "nnode" => meshes.last_mut().unwrap().nnode = t.num(),
            "blist" | "dlist" => {
                let (r, c): (usize, usize) = (t.num(), t.num());
                let list = ((0..r * c).map(|_| t.num()).collect(), r, c);
                let m = meshes.last_mut().unwrap();
                if w == "blist" {
                    m.blist = list;
                } else {
                    m.dlist = list;
                }
            }
            "S" => meshes.last_mut().unwrap().s = t.reals(),
            "r0_" => meshes.last_mut().unwrap().r0 = t.reals(),
            "B" => meshes.last_mut().unwrap().b = t.reals(),
            "phi0_" => meshes.last_mut().unwrap().phi0 = t.reals(),
            "point" => {
                let label = t.word().unwrap().to_string();
                meshes.last_mut().unwrap().points.push(Point {
                    label,
                    ..Point::default()
                });
            }
            "x" | "e" | "v" | "h" => {
                let vals = t.reals();
                let p = meshes.last_mut().unwrap().points.last_mut().unwrap();
                match w {
                    "x" => p.x = vals,
                    "e" => p.e = vals[0],
                    "v" => p.v = vals,
                    _ => p.h = Some(vals),
                }
            }
            other => panic!("unexpected token {other:?}"),
        }
    }
    meshes
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

/// The link-test output directories, one per compiler; `None` outside `make test`.
fn link_dirs() -> Option<Vec<(String, std::path::PathBuf)>> {
    let Ok(dir) = std::env::var("DSM_LINK_DIR") else {
        eprintln!("SKIPPED: DSM_LINK_DIR is not set (`make test` sets it after running the Fortran programs)");
        return None;
    };
    let compilers = std::env::var("DSM_LINK_COMPILERS").unwrap_or_else(|_| "gfortran".into());
    let dirs: Vec<_> = compilers
        .split_whitespace()
        .map(|c| {
            (
                c.to_string(),
                std::path::Path::new(&dir).join(format!("fortran-{c}")),
            )
        })
        .collect();
    assert!(!dirs.is_empty(), "DSM_LINK_COMPILERS names no compiler");
    Some(dirs)
}

fn read_meshes(path: &std::path::Path) -> Vec<Mesh> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parse(&text)
}

fn build(m: &Mesh) -> dsm::Model {
    LegacyInput {
        blist: &m.blist.0,
        blist_rows: m.blist.1,
        blist_cols: m.blist.2,
        dlist: &m.dlist.0,
        dlist_rows: m.dlist.1,
        dlist_cols: m.dlist.2,
        s: &m.s,
        r0: &m.r0,
        b: &m.b,
        phi0: &m.phi0,
        nnode: m.nnode,
    }
    .build()
    .unwrap()
}

/// Compares every point of `meshes` with the Rust API at relative tolerance `tol`
/// (energy; gradient and Hessian relative to their largest entry); returns the
/// number of points.
fn compare(what: &str, meshes: &[Mesh], tol: f64) -> usize {
    let mut npoints = 0;
    for (k, m) in meshes.iter().enumerate() {
        let model = build(m);
        let n = model.ndof();
        assert!(m.blist.1 > 0 && m.dlist.1 > 0, "{what}: empty lists");
        for p in &m.points {
            assert_eq!(p.x.len(), n);
            let mut g = vec![0.0; n];
            let e = model.energy_gradient(&p.x, &mut g).unwrap();
            let de = (e - p.e).abs() / e.abs().max(1e-300);
            let dv = max_rel(&p.v, &g);
            println!(
                "{what}: mesh {} ({} nodes), point {}: e = {:.16e}, |de|/e = {de:.2e}, max|dv|/max|v| = {dv:.2e}",
                k + 1,
                m.nnode,
                p.label,
                e
            );
            assert!(de <= tol, "{what}: energy: Fortran {} vs Rust {e}", p.e);
            assert!(dv <= tol, "{what}: gradient differs: {dv:e}");
            if let Some(hf) = &p.h {
                let mut h = vec![0.0; n * n];
                model.hessian_dense(&p.x, &mut h).unwrap();
                let dh = max_rel(hf, &h);
                println!("    max|dh|/max|h| = {dh:.2e} over {} entries", n * n);
                assert!(dh <= tol, "{what}: Hessian differs: {dh:e}");
            }
            npoints += 1;
        }
    }
    npoints
}

#[test]
fn fortran_results_match_the_rust_api() {
    let Some(dirs) = link_dirs() else { return };
    for (fc, dir) in dirs {
        let meshes = read_meshes(&dir.join("legacy_shared.txt"));
        assert_eq!(
            meshes.len(),
            2,
            "legacy_path runs two meshes (init, then re-init)"
        );
        assert_ne!(
            meshes[0].nnode, meshes[1].nnode,
            "the re-init uses a different mesh"
        );
        let npoints = compare(&format!("{fc} legacy_path"), &meshes, 1e-14);
        assert!(npoints >= 4, "expected at least 4 points, got {npoints}");
    }
}

#[test]
fn name_clash_program_matches_the_rust_api() {
    let Some(dirs) = link_dirs() else { return };
    for (fc, dir) in dirs {
        let meshes = read_meshes(&dir.join("name_clash.txt"));
        assert_eq!(meshes.len(), 1);
        assert_eq!(compare(&format!("{fc} name_clash"), &meshes, 1e-14), 1);
    }
}

#[test]
fn dsm_num_threads_matches_one_thread() {
    let Some(dirs) = link_dirs() else { return };
    for (fc, dir) in dirs {
        let one = read_meshes(&dir.join("threads_1.txt"));
        assert_eq!(compare(&format!("{fc} threads=1"), &one, 1e-14), 1);
        let unset = read_meshes(&dir.join("threads_unset.txt"));
        assert_eq!(compare(&format!("{fc} threads unset"), &unset, 1e-14), 1);
        let p1 = &one[0].points[0];
        assert!(
            one[0].blist.1 + one[0].dlist.1 >= dsm::model::PARALLEL_MIN_ELEMENTS,
            "the threads mesh must be large enough for threaded assembly"
        );
        for run in ["threads_2.txt", "threads_0.txt"] {
            let m = read_meshes(&dir.join(run));
            assert_eq!(compare(&format!("{fc} {run}"), &m, 1e-12), 1);
            let p = &m[0].points[0];
            assert_eq!(p.x, p1.x);
            let de = (p.e - p1.e).abs() / p1.e.abs();
            let dv = max_rel(&p.v, &p1.v);
            println!("{fc} {run} vs 1 thread: |de|/e = {de:.2e}, max|dv|/max|v| = {dv:.2e}");
            assert!(de <= 1e-12 && dv <= 1e-12, "{run}: {de:e}, {dv:e}");
        }
    }
}
