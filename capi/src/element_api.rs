//! `dsm_element_*`: one element of the Koiter shell models from its own
//! nodes' rest and current coordinates (the kernels the LAMMPS plugin in
//! `plugins/lammps/` calls per angle / dihedral). See `include/dsm.h`.

use super::{guard, out_ptr, slice_in, slice_out, write_out};
use dsm::error::Result;
use dsm::shell::element::{energy_gradient, ElementKind};
use dsm::shell::Koiter;

/// Shared body of the four calls: reads the arrays, evaluates, writes on success.
///
/// # Safety
/// `rest`, `x` readable for `nrest`, `nx` doubles; `gradient` NULL (only with
/// `ngradient == 0`) or writable for `ngradient` doubles; `energy` one write.
#[allow(clippy::too_many_arguments)]
unsafe fn element(
    kind: ElementKind,
    rest: *const f64,
    nrest: usize,
    x: *const f64,
    nx: usize,
    material: [f64; 3],
    weight: f64,
    energy: *mut f64,
    gradient: *mut f64,
    ngradient: usize,
) -> Result<()> {
    let ndof = 3 * kind.nodes();
    let energy = out_ptr(energy, "energy")?;
    let material = Koiter::new(material[0], material[1], material[2])?;
    // Lengths are checked by `energy_gradient` before any value is used, but
    // the reads below must not exceed them either: refuse wrong lengths first.
    for (name, len) in [("rest", nrest), ("x", nx)] {
        if len != ndof {
            return Err(dsm::error::DsmError::shape(format!(
                "{name}: a {} element needs {ndof} coordinates, got {len}",
                kind.name()
            )));
        }
    }
    if ngradient != 0 && ngradient != ndof {
        return Err(dsm::error::DsmError::shape(format!(
            "gradient: a {} element has {ndof} gradient entries, got {ngradient} (0: energy only)",
            kind.name()
        )));
    }
    // SAFETY: the caller guarantees the stated lengths (checked above).
    let (rest, x) = unsafe { (slice_in(rest, nrest, "rest")?, slice_in(x, nx, "x")?) };
    let mut g = [0.0; 18];
    let e = energy_gradient(kind, rest, x, material, weight, &mut g[..ndof])?;
    // SAFETY: NULL only with length 0; otherwise writable for `ngradient` by contract.
    let out = unsafe { slice_out(gradient, ngradient, "gradient")? };
    out.copy_from_slice(&g[..ngradient]);
    // SAFETY: checked by `out_ptr`.
    unsafe { write_out(energy, e) };
    Ok(())
}

/// Koiter membrane energy of one triangle and its gradient.
///
/// # Safety
/// `rest`, `x` readable for `nrest`, `nx` (= 9) doubles; `gradient` NULL with
/// `ngradient = 0`, or writable for 9 doubles; `energy` valid for one write.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_element_membrane(
    rest: *const f64,
    nrest: usize,
    x: *const f64,
    nx: usize,
    young: f64,
    poisson: f64,
    thickness: f64,
    energy: *mut f64,
    gradient: *mut f64,
    ngradient: usize,
) -> i32 {
    guard(|| {
        // SAFETY: pointer contract forwarded from the caller.
        unsafe {
            element(
                ElementKind::Membrane,
                rest,
                nrest,
                x,
                nx,
                [young, poisson, thickness],
                1.0,
                energy,
                gradient,
                ngradient,
            )
        }
    })
}

/// Hinge bending energy of one interior edge `[wing1, i, j, wing2]` and its gradient.
///
/// # Safety
/// As [`dsm_element_membrane`] with 12 coordinates.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_element_hinge(
    rest: *const f64,
    nrest: usize,
    x: *const f64,
    nx: usize,
    young: f64,
    poisson: f64,
    thickness: f64,
    energy: *mut f64,
    gradient: *mut f64,
    ngradient: usize,
) -> i32 {
    guard(|| {
        // SAFETY: pointer contract forwarded from the caller.
        unsafe {
            element(
                ElementKind::Hinge,
                rest,
                nrest,
                x,
                nx,
                [young, poisson, thickness],
                1.0,
                energy,
                gradient,
                ngradient,
            )
        }
    })
}

/// Triangle-averaged bending energy of one stencil `[c0, c1, c2, o0, o1, o2]`
/// with area weight `weight`, and its gradient.
///
/// # Safety
/// As [`dsm_element_membrane`] with 18 coordinates.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_element_averaged(
    rest: *const f64,
    nrest: usize,
    x: *const f64,
    nx: usize,
    young: f64,
    poisson: f64,
    thickness: f64,
    weight: f64,
    energy: *mut f64,
    gradient: *mut f64,
    ngradient: usize,
) -> i32 {
    guard(|| {
        // SAFETY: pointer contract forwarded from the caller.
        unsafe {
            element(
                ElementKind::Averaged,
                rest,
                nrest,
                x,
                nx,
                [young, poisson, thickness],
                weight,
                energy,
                gradient,
                ngradient,
            )
        }
    })
}

/// Quadratic-fit bending energy of one stencil `[c0, c1, c2, o0, o1, o2]`
/// with area weight `weight`, and its gradient.
///
/// # Safety
/// As [`dsm_element_membrane`] with 18 coordinates.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dsm_element_quadfit(
    rest: *const f64,
    nrest: usize,
    x: *const f64,
    nx: usize,
    young: f64,
    poisson: f64,
    thickness: f64,
    weight: f64,
    energy: *mut f64,
    gradient: *mut f64,
    ngradient: usize,
) -> i32 {
    guard(|| {
        // SAFETY: pointer contract forwarded from the caller.
        unsafe {
            element(
                ElementKind::QuadFit,
                rest,
                nrest,
                x,
                nx,
                [young, poisson, thickness],
                weight,
                energy,
                gradient,
                ngradient,
            )
        }
    })
}
