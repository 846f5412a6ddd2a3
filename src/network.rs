//! The legacy spring network of the thesis's Fortran module: edge springs
//! ([`BondTerm`]) and dihedral bending ([`DihedralTerm`]) with per-type parameters.
//!
//! [`LegacyInput`] carries the arrays of the Fortran `init` call (1-based ids,
//! column-major lists) and validates them with messages that name the argument
//! and the offending entry; [`LegacyInput::build`] turns them into a [`Model`].

use crate::element::ElementTerm;
use crate::error::{check_finite, try_copy, DsmError, Result};
use crate::kernels::bond_element::Bonds;
use crate::kernels::dihedral_element::{DihedralFamily, Dihedrals};
use crate::kernels::{bond, dihedral};
use crate::model::Model;

/// Harmonic edge springs `E = ks (r - r0)^2`, with per-type `ks` and `r0`.
pub type BondTerm = ElementTerm<Bonds, 2, 6>;

impl BondTerm {
    /// Bonds between 0-based node pairs; `types[e]` indexes `ks` and `r0` (0-based).
    /// `ks` is the spring constant itself (use [`bond::spring_constant`] for the legacy `S`).
    pub fn new(nodes: Vec<[usize; 2]>, types: Vec<usize>, ks: Vec<f64>, r0: Vec<f64>) -> Self {
        Self::from_kernel(Bonds {
            nodes,
            types,
            ks,
            r0,
        })
    }
    /// 0-based node pairs.
    pub fn pairs(&self) -> &[[usize; 2]] {
        &self.kernel().nodes
    }
    /// 0-based type of each bond.
    pub fn types(&self) -> &[usize] {
        &self.kernel().types
    }
    /// Spring constant `ks` and rest length `r0` of bond `e`.
    pub fn params(&self, e: usize) -> (f64, f64) {
        self.kernel().params(e)
    }
}

/// The network's dihedral family: named `"dihedral"`.
#[derive(Clone, Copy, Debug)]
pub struct NetworkDihedral;

impl DihedralFamily for NetworkDihedral {
    const NAME: &'static str = "dihedral";
}

/// Dihedral bending `E = kb (1 + cos(phi - phi0))`, with per-type `kb` and `phi0`.
pub type DihedralTerm = ElementTerm<Dihedrals<NetworkDihedral>, 4, 12>;

impl DihedralTerm {
    /// Hinges over 0-based nodes `(wing1, edge1, edge2, wing2)`; `types[e]` indexes
    /// `kb` and `phi0` (radians). `kb` is the constant itself (see [`dihedral::bending_constant`]).
    pub fn new(nodes: Vec<[usize; 4]>, types: Vec<usize>, kb: Vec<f64>, phi0: Vec<f64>) -> Self {
        Self::from_kernel(Dihedrals::new(nodes, types, kb, phi0))
    }
    /// 0-based node quadruples.
    pub fn quads(&self) -> &[[usize; 4]] {
        &self.kernel().nodes
    }
    /// 0-based type of each hinge.
    pub fn types(&self) -> &[usize] {
        &self.kernel().types
    }
    /// Constant `kb` and phase `phi0` (radians) of hinge `e`.
    pub fn params(&self, e: usize) -> (f64, f64) {
        self.kernel().params(e)
    }
}

/// The legacy `init` arguments, owned: the one owned form of them (the C ABI
/// copies the caller's arrays into it, [`crate::topology::LegacyModel::arrays`]
/// holds it for a mesh, the tests construct it directly). 1-based ids,
/// column-major lists, exactly as Fortran passes them; [`LegacyArrays::input`]
/// borrows it as the [`LegacyInput`] that validates and builds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LegacyArrays {
    /// Bond list, `blist_rows x blist_cols` column-major.
    pub blist: Vec<i32>,
    /// Rows of `blist`.
    pub blist_rows: usize,
    /// Columns of `blist` (3 when valid).
    pub blist_cols: usize,
    /// Dihedral list, `dlist_rows x dlist_cols` column-major.
    pub dlist: Vec<i32>,
    /// Rows of `dlist`.
    pub dlist_rows: usize,
    /// Columns of `dlist` (5 when valid).
    pub dlist_cols: usize,
    /// 2-D Young's modulus per bond type.
    pub s: Vec<f64>,
    /// Rest length per bond type.
    pub r0: Vec<f64>,
    /// Bending rigidity per dihedral type.
    pub b: Vec<f64>,
    /// Phase per dihedral type (radians).
    pub phi0: Vec<f64>,
    /// Number of nodes.
    pub nnode: i64,
}

impl LegacyArrays {
    /// The arrays from bond rows `(node1, node2, type)` and dihedral rows
    /// `(n1, n2, n3, n4, type)` (1-based, as Fortran), stored column-major.
    pub fn from_rows(
        nnode: usize,
        blist: &[[i32; 3]],
        dlist: &[[i32; 5]],
        s: Vec<f64>,
        r0: Vec<f64>,
        b: Vec<f64>,
        phi0: Vec<f64>,
    ) -> Self {
        LegacyArrays {
            blist: column_major(blist),
            blist_rows: blist.len(),
            blist_cols: 3,
            dlist: column_major(dlist),
            dlist_rows: dlist.len(),
            dlist_cols: 5,
            s,
            r0,
            b,
            phi0,
            nnode: nnode as i64,
        }
    }
    /// Borrows the arrays as a [`LegacyInput`].
    pub fn input(&self) -> LegacyInput<'_> {
        LegacyInput {
            blist: &self.blist,
            blist_rows: self.blist_rows,
            blist_cols: self.blist_cols,
            dlist: &self.dlist,
            dlist_rows: self.dlist_rows,
            dlist_cols: self.dlist_cols,
            s: &self.s,
            r0: &self.r0,
            b: &self.b,
            phi0: &self.phi0,
            nnode: self.nnode,
        }
    }
}

/// `rows` as Fortran stores them: column-major `rows.len() x N`.
fn column_major<const N: usize>(rows: &[[i32; N]]) -> Vec<i32> {
    let mut out = Vec::with_capacity(rows.len() * N);
    for c in 0..N {
        out.extend(rows.iter().map(|r| r[c]));
    }
    out
}

/// The arguments of the legacy Fortran `init`, as the caller passed them.
///
/// Lists are column-major with 1-based ids, exactly as Fortran stores them:
/// `blist` is `nbond x 3` (`node1, node2, type`), `dlist` is `ndihedral x 5`
/// (`n1, n2, n3, n4, type`). `s`, `r0` are per bond type, `b`, `phi0` (radians)
/// per dihedral type.
#[derive(Clone, Copy, Debug)]
pub struct LegacyInput<'a> {
    /// Bond list, column-major, `blist_rows x blist_cols` (must be 3 columns).
    pub blist: &'a [i32],
    /// Rows of `blist` (number of bonds).
    pub blist_rows: usize,
    /// Columns of `blist` (must be 3).
    pub blist_cols: usize,
    /// Dihedral list, column-major, `dlist_rows x dlist_cols` (must be 5 columns).
    pub dlist: &'a [i32],
    /// Rows of `dlist` (number of dihedrals).
    pub dlist_rows: usize,
    /// Columns of `dlist` (must be 5).
    pub dlist_cols: usize,
    /// 2-D Young's modulus per bond type (`ks = S sqrt(3)/4`).
    pub s: &'a [f64],
    /// Rest length per bond type.
    pub r0: &'a [f64],
    /// Bending rigidity per dihedral type (`kb = B 2/sqrt(3)`).
    pub b: &'a [f64],
    /// Phase per dihedral type, radians (`phi0 = phi_rest - pi` for zero rest energy).
    pub phi0: &'a [f64],
    /// Number of nodes (`ndof = 3 nnode`).
    pub nnode: i64,
}

/// Largest `nnode` the legacy API accepts: `ndof = 3 nnode` must fit a 32-bit
/// (default Fortran) integer, as the legacy `x(ndof)` dummies need, and node
/// ids are 32-bit in `blist`/`dlist`. `i32::MAX / 3 = 715_827_882`.
pub const MAX_NNODE: i64 = (i32::MAX / 3) as i64;

/// Checks the size arguments of the legacy `init` (no array is read): `nnode`
/// in `1..=MAX_NNODE`, 3 columns in `blist` and 5 in `dlist`, row counts whose
/// products with the column counts fit memory, and one `S`/`r0_` and one
/// `B`/`phi0_` entry per type. Returns `nnode`. The C ABI calls this before it
/// touches the caller's arrays.
#[allow(clippy::too_many_arguments)]
pub fn check_legacy_sizes(
    blist_rows: usize,
    blist_cols: usize,
    dlist_rows: usize,
    dlist_cols: usize,
    ns: usize,
    nr0: usize,
    nb: usize,
    nphi0: usize,
    nnode: i64,
) -> Result<usize> {
    if nnode <= 0 {
        return Err(DsmError::invalid(format!(
            "nnode = {nnode} must be positive"
        )));
    }
    if nnode > MAX_NNODE {
        return Err(DsmError::invalid(format!(
            "nnode = {nnode} is too large: at most {MAX_NNODE}, so that ndof = 3 * nnode fits a 32-bit integer"
        )));
    }
    for (name, rows, cols, want) in [
        ("blist", blist_rows, blist_cols, 3),
        ("dlist", dlist_rows, dlist_cols, 5),
    ] {
        if cols != want {
            return Err(DsmError::shape(format!(
                "size({name}, 2) = {cols}, expected {want}"
            )));
        }
        if rows > isize::MAX as usize / (4 * want) {
            return Err(DsmError::shape(format!(
                "size({name}, 1) = {rows} is larger than any array can be"
            )));
        }
    }
    check_same_size("S", ns, "r0_", nr0)?;
    check_same_size("B", nb, "phi0_", nphi0)?;
    for (name, n) in [("S", ns), ("B", nb)] {
        if n > isize::MAX as usize / 8 {
            return Err(DsmError::shape(format!(
                "size({name}) = {n} is larger than any array can be"
            )));
        }
    }
    Ok(nnode as usize)
}

/// Rejects a negative entry of a parameter array, naming it 1-based.
fn check_non_negative(name: &str, values: &[f64], what: &str) -> Result<()> {
    match values.iter().position(|&v| v < 0.0) {
        None => Ok(()),
        Some(i) => Err(DsmError::invalid(format!(
            "{name}({}) = {} is negative: {what} must be >= 0",
            i + 1,
            values[i]
        ))),
    }
}

impl LegacyInput<'_> {
    /// Validates the arrays and builds the model. Error messages name the Fortran
    /// argument and the 1-based entry, e.g. `blist(3,2) = 17 is outside 1..nnode = 12`.
    ///
    /// Beyond what the thesis's module checks, a bond joining a node to itself,
    /// a dihedral naming a node twice, and a negative `S`, `r0_` or `B` are
    /// rejected: each gives a meaningless energy (a constant, or the mirror
    /// image of a legal one) that the thesis's module accepted silently.
    pub fn build(&self) -> Result<Model> {
        let nnode = check_legacy_sizes(
            self.blist_rows,
            self.blist_cols,
            self.dlist_rows,
            self.dlist_cols,
            self.s.len(),
            self.r0.len(),
            self.b.len(),
            self.phi0.len(),
            self.nnode,
        )?;
        check_list_shape(
            "blist",
            self.blist.len(),
            self.blist_rows,
            self.blist_cols,
            3,
        )?;
        check_list_shape(
            "dlist",
            self.dlist.len(),
            self.dlist_rows,
            self.dlist_cols,
            5,
        )?;
        check_finite("S", self.s)?;
        check_finite("r0_", self.r0)?;
        check_finite("B", self.b)?;
        check_finite("phi0_", self.phi0)?;
        check_non_negative("S", self.s, "a 2-D Young's modulus")?;
        check_non_negative("r0_", self.r0, "a rest length")?;
        check_non_negative("B", self.b, "a bending rigidity")?;
        let bonds = read_list::<2>(
            "blist",
            self.blist,
            self.blist_rows,
            nnode,
            self.s.len(),
            "S",
        )?;
        let dihedrals = read_list::<4>(
            "dlist",
            self.dlist,
            self.dlist_rows,
            nnode,
            self.b.len(),
            "B",
        )?;
        let (bond_nodes, bond_types) = bonds.into_iter().unzip();
        let (dih_nodes, dih_types) = dihedrals.into_iter().unzip();
        let ks = self.s.iter().map(|&s| bond::spring_constant(s)).collect();
        let kb = self
            .b
            .iter()
            .map(|&b| dihedral::bending_constant(b))
            .collect();
        Model::new(nnode)
            .with_term(BondTerm::new(
                bond_nodes,
                bond_types,
                ks,
                try_copy("r0_", self.r0)?,
            ))?
            .with_term(DihedralTerm::new(
                dih_nodes,
                dih_types,
                kb,
                try_copy("phi0_", self.phi0)?,
            ))
    }
}

fn check_list_shape(name: &str, len: usize, rows: usize, cols: usize, want: usize) -> Result<()> {
    if cols != want {
        return Err(DsmError::shape(format!(
            "size({name}, 2) = {cols}, expected {want}"
        )));
    }
    if rows.checked_mul(cols) != Some(len) {
        return Err(DsmError::shape(format!(
            "{name} holds {len} entries, expected size({name}, 1) * {cols} = {rows} * {cols}"
        )));
    }
    Ok(())
}

fn check_same_size(a: &str, na: usize, b: &str, nb: usize) -> Result<()> {
    if na == nb {
        Ok(())
    } else {
        Err(DsmError::shape(format!(
            "size({a}) = {na} but size({b}) = {nb}; they must match (one entry per type)"
        )))
    }
}

/// Reads a column-major 1-based element list with `N` node columns and a type
/// column; returns 0-based `(nodes, type)` per row. A row naming a node twice
/// is rejected (naming the repeated entry and its first occurrence).
fn read_list<const N: usize>(
    name: &str,
    list: &[i32],
    rows: usize,
    nnode: usize,
    ntypes: usize,
    type_array: &str,
) -> Result<Vec<([usize; N], usize)>> {
    let entry = |r: usize, c: usize| list[r + rows * c];
    let mut out = Vec::new();
    crate::error::reserve(&mut out, name, rows)?;
    for r in 0..rows {
        let mut nodes = [0usize; N];
        for (c, slot) in nodes.iter_mut().enumerate() {
            let v = entry(r, c);
            if v < 1 || v as usize > nnode {
                return Err(DsmError::invalid(format!(
                    "{name}({},{}) = {v} is outside 1..nnode = {nnode}",
                    r + 1,
                    c + 1
                )));
            }
            *slot = v as usize - 1;
        }
        for c in 1..N {
            if let Some(first) = (0..c).find(|&k| nodes[k] == nodes[c]) {
                return Err(DsmError::invalid(format!(
                    "{name}({r1},{c1}) = {v} repeats {name}({r1},{f1}): {what}",
                    r1 = r + 1,
                    c1 = c + 1,
                    f1 = first + 1,
                    v = nodes[c] + 1,
                    what = if N == 2 {
                        "a bond needs two different nodes"
                    } else {
                        "a dihedral needs four different nodes"
                    }
                )));
            }
        }
        let t = entry(r, N);
        if t < 1 || t as usize > ntypes {
            return Err(DsmError::invalid(format!(
                "{name}({},{}) = {t} is not a type: size({type_array}) = {ntypes}",
                r + 1,
                N + 1
            )));
        }
        out.push((nodes, t as usize - 1));
    }
    Ok(out)
}
