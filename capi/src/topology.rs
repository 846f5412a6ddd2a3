//! `dsm_build_topology*`: the legacy topology builder for C and Fortran
//! callers (Fortran: `build_topology`), so a legacy program can go from a
//! triangle mesh to `init` without the MATLAB preprocessor.
//!
//! Two calls: `dsm_build_topology_sizes` gives the array sizes, then
//! `dsm_build_topology` fills caller-allocated arrays of exactly those sizes.
//! Both build the same deterministic result from the same inputs.

use super::{check_byte_len, guard, out_ptr, slice_in, slice_out, write_out};
use dsm::error::{DsmError, Result};
use dsm::topology::{build_legacy, BuildOptions, LegacyModel, Orientation, ShellMaterial};

/// Degenerate-triangle tolerance of the C/Fortran builder (area <= 1e-12 * longest edge²).
pub const DEGENERATE_TOLERANCE: f64 = 1e-12;

/// Reads the mesh and options and runs the builder with legacy `S`, `B` = (1, 1)
/// (sizes do not depend on them) or from the material.
///
/// # Safety
/// `tri` readable for `ntri` i32 values, `x` for `nx` doubles (NULL only with length 0).
#[allow(clippy::too_many_arguments)]
unsafe fn build(
    tri: *const i32,
    ntri: usize,
    x: *const f64,
    nx: usize,
    material: Option<(f64, f64, f64)>,
    r0_tol: f64,
    phi0_tol: f64,
    reorient: i32,
) -> Result<LegacyModel> {
    // Shapes first: nothing is read before they are known to be consistent.
    if !ntri.is_multiple_of(3) {
        return Err(DsmError::shape(format!(
            "ntri = {ntri} entries is not ntriangle * 3 (tri is ntriangle x 3, column-major)"
        )));
    }
    if !nx.is_multiple_of(3) {
        return Err(DsmError::shape(format!(
            "nx = {nx} is not 3 * nnode (x is node-major, x(3, nnode))"
        )));
    }
    check_byte_len::<i32>(ntri, "tri")?;
    check_byte_len::<f64>(nx, "x")?;
    // SAFETY: pointer contract forwarded from the caller.
    let (tri, x) = unsafe { (slice_in(tri, ntri, "tri")?, slice_in(x, nx, "x")?) };
    let nnode = x.len() / 3;
    let nt = tri.len() / 3;
    let mut triangles = Vec::new();
    dsm::error::reserve(&mut triangles, "the triangle list", nt)?;
    for t in 0..nt {
        let mut ids = [0usize; 3];
        for (c, slot) in ids.iter_mut().enumerate() {
            let v = tri[t + nt * c];
            if v < 1 || v as usize > nnode {
                return Err(DsmError::invalid(format!(
                    "tri({},{}) = {v} is outside 1..nnode = {nnode}",
                    t + 1,
                    c + 1
                )));
            }
            *slot = v as usize - 1;
        }
        triangles.push(ids);
    }
    let mut points: Vec<[f64; 3]> = Vec::new();
    dsm::error::reserve(&mut points, "the node list", nnode)?;
    points.extend(x.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
    let tol = |name: &str, v: f64| -> Result<Option<f64>> {
        if v.is_nan() {
            Err(DsmError::non_finite(format!("{name} is NaN")))
        } else if v < 0.0 {
            Ok(None)
        } else {
            Ok(Some(v))
        }
    };
    let orientation = match reorient {
        0 => Orientation::Reject,
        1 => Orientation::Reorient,
        r => {
            return Err(DsmError::invalid(format!(
                "reorient = {r} must be 0 (reject inconsistent orientation) or 1 (re-orient)"
            )))
        }
    };
    let opts = BuildOptions {
        r0_tolerance: tol("r0_tol", r0_tol)?,
        phi0_tolerance: tol("phi0_tol", phi0_tol)?,
        orientation,
        degenerate_tolerance: DEGENERATE_TOLERANCE,
    };
    let (s, b) = match material {
        Some((e, nu, t)) => ShellMaterial::new(e, nu, t)?.legacy_parameters(),
        None => (1.0, 1.0),
    };
    build_legacy(&points, &triangles, s, b, &opts)
}

/// Sizes of the arrays [`dsm_build_topology`] fills: bonds, bond types,
/// dihedrals, dihedral types (written only on success).
///
/// # Safety
/// `tri` readable for `ntri`, `x` for `nx` values; each size pointer valid for one write.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_build_topology_sizes(
    tri: *const i32,
    ntri: usize,
    x: *const f64,
    nx: usize,
    r0_tol: f64,
    phi0_tol: f64,
    reorient: i32,
    nbond: *mut usize,
    nbond_type: *mut usize,
    ndihedral: *mut usize,
    ndihedral_type: *mut usize,
) -> i32 {
    guard(|| {
        let outs = [
            out_ptr(nbond, "nbond")?,
            out_ptr(nbond_type, "nbond_type")?,
            out_ptr(ndihedral, "ndihedral")?,
            out_ptr(ndihedral_type, "ndihedral_type")?,
        ];
        // SAFETY: pointer contract forwarded from the caller.
        let m = unsafe { build(tri, ntri, x, nx, None, r0_tol, phi0_tol, reorient)? };
        let a = &m.arrays;
        let sizes = [a.blist_rows, a.r0.len(), a.dlist_rows, a.phi0.len()];
        for (p, v) in outs.into_iter().zip(sizes) {
            // SAFETY: checked by `out_ptr`.
            unsafe { write_out(p, v) };
        }
        Ok(())
    })
}

/// Builds the legacy `init` arrays from a triangle mesh and a material
/// (`S = E t`, `B = E t³ / (12 (1 - nu²))`); every output is written only on
/// success and must have exactly the size [`dsm_build_topology_sizes`] reported.
///
/// # Safety
/// Inputs readable and outputs writable for their stated lengths (NULL only with length 0).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_build_topology(
    tri: *const i32,
    ntri: usize,
    x: *const f64,
    nx: usize,
    young: f64,
    poisson: f64,
    thickness: f64,
    r0_tol: f64,
    phi0_tol: f64,
    reorient: i32,
    blist: *mut i32,
    nblist: usize,
    dlist: *mut i32,
    ndlist: usize,
    s: *mut f64,
    ns: usize,
    r0: *mut f64,
    nr0: usize,
    b: *mut f64,
    nb: usize,
    phi0: *mut f64,
    nphi0: usize,
) -> i32 {
    guard(|| {
        let material = Some((young, poisson, thickness));
        // Every output is borrowed (NULL, alignment, byte size) before the
        // build and before anything is written: a bad later argument leaves
        // the earlier outputs untouched.
        // SAFETY: pointer contract forwarded from the caller; the six outputs
        // are distinct caller arrays.
        let outs = unsafe {
            (
                slice_out(blist, nblist, "blist")?,
                slice_out(dlist, ndlist, "dlist")?,
                slice_out(s, ns, "S")?,
                slice_out(r0, nr0, "r0_")?,
                slice_out(b, nb, "B")?,
                slice_out(phi0, nphi0, "phi0_")?,
            )
        };
        // SAFETY: pointer contract forwarded from the caller.
        let m = unsafe { build(tri, ntri, x, nx, material, r0_tol, phi0_tol, reorient)? };
        let a = &m.arrays;
        let want = [
            ("blist", nblist, a.blist.len()),
            ("dlist", ndlist, a.dlist.len()),
            ("S", ns, a.s.len()),
            ("r0_", nr0, a.r0.len()),
            ("B", nb, a.b.len()),
            ("phi0_", nphi0, a.phi0.len()),
        ];
        for (name, got, need) in want {
            if got != need {
                return Err(DsmError::shape(format!(
                    "{name} has {got} entries, the mesh needs {need} (see dsm_build_topology_sizes)"
                )));
            }
        }
        // Lengths checked above: every copy succeeds.
        outs.0.copy_from_slice(&a.blist);
        outs.1.copy_from_slice(&a.dlist);
        outs.2.copy_from_slice(&a.s);
        outs.3.copy_from_slice(&a.r0);
        outs.4.copy_from_slice(&a.b);
        outs.5.copy_from_slice(&a.phi0);
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use dsm::mesh::rectangle_equilateral;

    /// The C path gives the same arrays as the Rust builder (oracle: `build_legacy`
    /// itself, whose rest-state properties are tested in tests/topology_builder.rs).
    #[test]
    fn c_builder_matches_the_rust_builder() {
        let mesh = rectangle_equilateral(3, 2, 1.0);
        let nt = mesh.triangles.len();
        let mut tri = vec![0i32; 3 * nt];
        for (t, v) in mesh.triangles.iter().enumerate() {
            for c in 0..3 {
                tri[t + nt * c] = v[c] as i32 + 1;
            }
        }
        let x = mesh.coordinates();
        let mut sz = [0usize; 4];
        let [p0, p1, p2, p3] = sz.each_mut().map(|r| r as *mut usize);
        // SAFETY: all pointers valid for their lengths.
        let st = unsafe {
            dsm_build_topology_sizes(
                tri.as_ptr(),
                tri.len(),
                x.as_ptr(),
                x.len(),
                1e-9,
                1e-9,
                0,
                p0,
                p1,
                p2,
                p3,
            )
        };
        assert_eq!(st, 0);
        let (e, nu, t) = (100.0, 0.25, 0.1);
        let mat = ShellMaterial::new(e, nu, t).unwrap();
        let (s_ref, b_ref) = mat.legacy_parameters();
        let opts = BuildOptions {
            r0_tolerance: Some(1e-9),
            phi0_tolerance: Some(1e-9),
            degenerate_tolerance: DEGENERATE_TOLERANCE,
            ..Default::default()
        };
        let reference = build_legacy(&mesh.points, &mesh.triangles, s_ref, b_ref, &opts).unwrap();
        assert_eq!(
            sz,
            [
                reference.arrays.blist_rows,
                1,
                reference.arrays.dlist_rows,
                1
            ]
        );
        let mut bl = vec![0i32; 3 * sz[0]];
        let mut dl = vec![0i32; 5 * sz[2]];
        let (mut s, mut r0, mut b, mut phi0) = (
            vec![0.0; sz[1]],
            vec![0.0; sz[1]],
            vec![0.0; sz[3]],
            vec![0.0; sz[3]],
        );
        // SAFETY: all pointers valid for their lengths.
        let st = unsafe {
            dsm_build_topology(
                tri.as_ptr(),
                tri.len(),
                x.as_ptr(),
                x.len(),
                e,
                nu,
                t,
                1e-9,
                1e-9,
                0,
                bl.as_mut_ptr(),
                bl.len(),
                dl.as_mut_ptr(),
                dl.len(),
                s.as_mut_ptr(),
                s.len(),
                r0.as_mut_ptr(),
                r0.len(),
                b.as_mut_ptr(),
                b.len(),
                phi0.as_mut_ptr(),
                phi0.len(),
            )
        };
        assert_eq!(st, 0, "{}", crate::error::last_error_string());
        let reference = reference.arrays;
        assert_eq!(bl, reference.blist);
        assert_eq!(dl, reference.dlist);
        assert_eq!(
            (s, r0, b, phi0),
            (reference.s, reference.r0, reference.b, reference.phi0)
        );

        // wrong output size: status ShapeMismatch, outputs untouched
        let mut short = vec![-7i32; 3 * sz[0] - 1];
        // SAFETY: all pointers valid for their lengths.
        let st = unsafe {
            dsm_build_topology(
                tri.as_ptr(),
                tri.len(),
                x.as_ptr(),
                x.len(),
                e,
                nu,
                t,
                1e-9,
                1e-9,
                0,
                short.as_mut_ptr(),
                short.len(),
                dl.as_mut_ptr(),
                dl.len(),
                std::ptr::null_mut(),
                0,
                std::ptr::null_mut(),
                0,
                std::ptr::null_mut(),
                0,
                std::ptr::null_mut(),
                0,
            )
        };
        assert_eq!(st, dsm::Status::ShapeMismatch.code());
        assert!(short.iter().all(|&v| v == -7));
        let msg = crate::error::last_error_string();
        assert!(
            msg.starts_with(&format!(
                "blist has {} entries, the mesh needs {}",
                3 * sz[0] - 1,
                3 * sz[0]
            )),
            "{msg}"
        );

        // bad node id, named with its Fortran index
        tri[nt] = 99;
        // SAFETY: all pointers valid for their lengths.
        let st = unsafe {
            dsm_build_topology_sizes(
                tri.as_ptr(),
                tri.len(),
                x.as_ptr(),
                x.len(),
                -1.0,
                -1.0,
                0,
                p0,
                p1,
                p2,
                p3,
            )
        };
        assert_eq!(st, dsm::Status::InvalidArgument.code());
        assert_eq!(
            crate::error::last_error_string(),
            format!("tri(1,2) = 99 is outside 1..nnode = {}", mesh.nnode())
        );
        // a NULL size pointer
        // SAFETY: NULL is rejected before any write.
        let st = unsafe {
            dsm_build_topology_sizes(
                tri.as_ptr(),
                tri.len(),
                x.as_ptr(),
                x.len(),
                -1.0,
                -1.0,
                0,
                std::ptr::null_mut(),
                p1,
                p2,
                p3,
            )
        };
        assert_eq!(st, dsm::Status::NullPointer.code());
    }
}
