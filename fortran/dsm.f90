! dsm.f90 -- drop-in replacement for the thesis's Fortran module `dsm`
! (Appendix B), on top of the C ABI of the Rust library (include/dsm.h).
!
! Legacy procedures, with exactly the thesis's dummy arguments:
!   init(blist, dlist, S, r0_, B, phi0_, nnode)   assumed-shape arrays, 1-based ids
!   compev(x, e, v)                               energy and gradient
!   comph(x, h)                                   exact Hessian
!   comphdiff(x, h)                               central differences, eps0 = 1d-5
! x(ndof), v(ndof), h(ndof,ndof) are explicit-shape with the module's ndof = 3*nnode,
! so callers may pass x(3,nnode) by sequence association or the head of a longer array.
!
! Each takes optional trailing `stat` and `errmsg`. Without `stat`, bad input prints
! "dsm: <entry>: <message>" to stderr and stops with `error stop <status>` (nonzero).
! With `stat`, the status is returned (0 = success) and `errmsg` (if present) gets the
! message (blank on success); on failure no output argument is touched.
!
! New entry points (new names, for new code): compe (energy only), comph_sparse_nnz,
! comph_sparse (CSC, 1-based), hessvec (Hessian-vector product), count_degenerate,
! dsm_ndof, dsm_finalize, dsm_last_error, the DSM_* status constants, and
! minimize (L-BFGS / CG / FIRE / Newton on the current model, all DOFs free;
! methods DSM_MIN_LBFGS = 0, DSM_MIN_CG = 1, DSM_MIN_FIRE = 2, DSM_MIN_NEWTON = 3).
module dsm
  use, intrinsic :: iso_c_binding, only: c_int32_t, c_int64_t, c_size_t, c_double, c_char
  use, intrinsic :: iso_fortran_env, only: error_unit
  implicit none
  private

  public :: init, compev, comph, comphdiff
  public :: compe, comph_sparse_nnz, comph_sparse, hessvec, count_degenerate
  public :: dsm_ndof, dsm_finalize, dsm_last_error
  public :: build_topology
  public :: minimize

  integer, parameter, public :: DSM_OK = 0, DSM_INVALID_ARGUMENT = 1, &
    DSM_SHAPE_MISMATCH = 2, DSM_NON_FINITE = 3, DSM_NOT_INITIALIZED = 4, &
    DSM_NULL_POINTER = 5, DSM_NUMERICAL_FAILURE = 6, DSM_BUFFER_TOO_SMALL = 7, &
    DSM_INTERNAL = 99
  !> Minimizers of `minimize` (dsm.h DSM_MIN_*).
  integer, parameter, public :: DSM_MIN_LBFGS = 0, DSM_MIN_CG = 1, DSM_MIN_FIRE = 2, &
    DSM_MIN_NEWTON = 3

  !> C layout of DsmMinOptions / DsmMinResult (include/dsm.h).
  type, bind(C) :: dsm_min_options
    real(c_double) :: grad_max, grad_norm, energy_change
    integer(c_size_t) :: max_iterations, max_evaluations, memory
    real(c_double) :: max_step
  end type
  type, bind(C) :: dsm_min_result
    real(c_double) :: energy, grad_max, grad_norm
    integer(c_size_t) :: iterations, evaluations
    integer(c_int32_t) :: reason, converged
  end type

  !> Degrees of freedom of the current model (3*nnode); 0 before init.
  integer :: ndof = 0

  interface
    integer(c_int32_t) function c_legacy_init(blist, blist_rows, blist_cols, dlist, &
        dlist_rows, dlist_cols, s, ns, r0, nr0, b, nb, phi0, nphi0, nnode) &
        bind(C, name='dsm_legacy_init')
      import :: c_int32_t, c_int64_t, c_size_t, c_double
      integer(c_int32_t), intent(in) :: blist(*), dlist(*)
      integer(c_size_t), value :: blist_rows, blist_cols, dlist_rows, dlist_cols
      real(c_double), intent(in) :: s(*), r0(*), b(*), phi0(*)
      integer(c_size_t), value :: ns, nr0, nb, nphi0
      integer(c_int64_t), value :: nnode
    end function

    integer(c_int32_t) function c_legacy_free() bind(C, name='dsm_legacy_free')
      import :: c_int32_t
    end function

    integer(c_int32_t) function c_legacy_compe(x, nx, e) bind(C, name='dsm_legacy_compe')
      import :: c_int32_t, c_size_t, c_double
      real(c_double), intent(in) :: x(*)
      integer(c_size_t), value :: nx
      real(c_double), intent(inout) :: e
    end function

    integer(c_int32_t) function c_legacy_compev(x, nx, e, v, nv) &
        bind(C, name='dsm_legacy_compev')
      import :: c_int32_t, c_size_t, c_double
      real(c_double), intent(in) :: x(*)
      integer(c_size_t), value :: nx, nv
      real(c_double), intent(inout) :: e, v(*)
    end function

    integer(c_int32_t) function c_legacy_comph(x, nx, h, nh) bind(C, name='dsm_legacy_comph')
      import :: c_int32_t, c_size_t, c_double
      real(c_double), intent(in) :: x(*)
      integer(c_size_t), value :: nx, nh
      real(c_double), intent(inout) :: h(*)
    end function

    integer(c_int32_t) function c_legacy_comphdiff(x, nx, h, nh) &
        bind(C, name='dsm_legacy_comphdiff')
      import :: c_int32_t, c_size_t, c_double
      real(c_double), intent(in) :: x(*)
      integer(c_size_t), value :: nx, nh
      real(c_double), intent(inout) :: h(*)
    end function

    integer(c_int32_t) function c_legacy_sparse_nnz(nnz) bind(C, name='dsm_legacy_sparse_nnz')
      import :: c_int32_t, c_size_t
      integer(c_size_t), intent(inout) :: nnz
    end function

    integer(c_int32_t) function c_legacy_sparse_pattern(index_base, col_ptr, ncol_ptr, &
        row_idx, nrow_idx) bind(C, name='dsm_legacy_sparse_pattern')
      import :: c_int32_t, c_int64_t, c_size_t
      integer(c_int32_t), value :: index_base
      integer(c_int64_t), intent(inout) :: col_ptr(*), row_idx(*)
      integer(c_size_t), value :: ncol_ptr, nrow_idx
    end function

    integer(c_int32_t) function c_legacy_sparse_values(x, nx, values, nvalues) &
        bind(C, name='dsm_legacy_sparse_values')
      import :: c_int32_t, c_size_t, c_double
      real(c_double), intent(in) :: x(*)
      integer(c_size_t), value :: nx, nvalues
      real(c_double), intent(inout) :: values(*)
    end function

    integer(c_int32_t) function c_legacy_hvp(x, nx, v, nv, out, nout) &
        bind(C, name='dsm_legacy_hvp')
      import :: c_int32_t, c_size_t, c_double
      real(c_double), intent(in) :: x(*), v(*)
      integer(c_size_t), value :: nx, nv, nout
      real(c_double), intent(inout) :: out(*)
    end function

    integer(c_int32_t) function c_legacy_degenerate_count(x, nx, count) &
        bind(C, name='dsm_legacy_degenerate_count')
      import :: c_int32_t, c_size_t, c_double
      real(c_double), intent(in) :: x(*)
      integer(c_size_t), value :: nx
      integer(c_size_t), intent(inout) :: count
    end function

    integer(c_int32_t) function c_min_options_default(opt) &
        bind(C, name='dsm_min_options_default')
      import :: c_int32_t, dsm_min_options
      type(dsm_min_options), intent(inout) :: opt
    end function

    integer(c_int32_t) function c_legacy_minimize(method, opt, x0, ndof, x_out, res) &
        bind(C, name='dsm_legacy_minimize')
      import :: c_int32_t, c_size_t, c_double, dsm_min_options, dsm_min_result
      integer(c_int32_t), value :: method
      type(dsm_min_options), intent(in) :: opt
      real(c_double), intent(in) :: x0(*)
      integer(c_size_t), value :: ndof
      real(c_double), intent(inout) :: x_out(*)
      type(dsm_min_result), intent(inout) :: res
    end function

    integer(c_size_t) function c_last_error_message(buf, len) &
        bind(C, name='dsm_last_error_message')
      import :: c_size_t, c_char
      character(kind=c_char), intent(inout) :: buf(*)
      integer(c_size_t), value :: len
    end function
  end interface

contains

  ! ---------------------------------------------------------------------------
  !> Module initialisation: bond list blist(nbond,3) = (node1, node2, type),
  !> dihedral list dlist(ndihedral,5) = (n1, n2, n3, n4, type), 1-based; per bond
  !> type S (2-D Young's modulus) and r0_ (rest length); per dihedral type B
  !> (bending rigidity) and phi0_ (radians). Any array may be a non-contiguous
  !> section; zero bonds or zero dihedrals are legal. A new init replaces the
  !> previous model; a failed init keeps it.
  subroutine init(blist, dlist, S, r0_, B, phi0_, nnode, stat, errmsg)
    integer, intent(in) :: blist(:,:), dlist(:,:)
    double precision, intent(in) :: S(:), r0_(:), B(:), phi0_(:)
    integer, intent(in) :: nnode
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    ! Contiguous copies: the caller may pass strided sections.
    integer(c_int32_t), allocatable :: bl(:,:), dl(:,:)
    real(c_double), allocatable :: cs(:), cr0(:), cb(:), cphi0(:)
    integer(c_int32_t) :: st
    allocate(bl(size(blist,1), size(blist,2)), dl(size(dlist,1), size(dlist,2)))
    allocate(cs(size(S)), cr0(size(r0_)), cb(size(B)), cphi0(size(phi0_)))
    bl = int(blist, c_int32_t)
    dl = int(dlist, c_int32_t)
    cs = S
    cr0 = r0_
    cb = B
    cphi0 = phi0_
    st = c_legacy_init(bl, int(size(blist,1), c_size_t), int(size(blist,2), c_size_t), &
                       dl, int(size(dlist,1), c_size_t), int(size(dlist,2), c_size_t), &
                       cs, int(size(S), c_size_t), cr0, int(size(r0_), c_size_t), &
                       cb, int(size(B), c_size_t), cphi0, int(size(phi0_), c_size_t), &
                       int(nnode, c_int64_t))
    if (st == DSM_OK) ndof = 3 * nnode
    call finish('init', st, stat, errmsg)
  end subroutine init

  ! ---------------------------------------------------------------------------
  !> Energy e and gradient v = de/dx at x; x(3*i-2:3*i) are node i's coordinates.
  subroutine compev(x, e, v, stat, errmsg)
    double precision, intent(in) :: x(ndof)
    double precision, intent(out) :: e, v(ndof)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    st = c_legacy_compev(x, int(ndof, c_size_t), e, v, int(ndof, c_size_t))
    call finish('compev', st, stat, errmsg)
  end subroutine compev

  ! ---------------------------------------------------------------------------
  !> Exact Hessian h(i,j) = d2e/dxi dxj at x (finite on degenerate elements).
  subroutine comph(x, h, stat, errmsg)
    double precision, intent(in) :: x(ndof)
    double precision, intent(out) :: h(ndof, ndof)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    st = c_legacy_comph(x, int(ndof, c_size_t), h, int(ndof, c_size_t)**2)
    call finish('comph', st, stat, errmsg)
  end subroutine comph

  ! ---------------------------------------------------------------------------
  !> Hessian by central differences of compev, eps0 = 1d-5: h(:,i) = (v(x+eps0 e_i) - v(x-eps0 e_i))/(2 eps0).
  subroutine comphdiff(x, h, stat, errmsg)
    double precision, intent(in) :: x(ndof)
    double precision, intent(out) :: h(ndof, ndof)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    st = c_legacy_comphdiff(x, int(ndof, c_size_t), h, int(ndof, c_size_t)**2)
    call finish('comphdiff', st, stat, errmsg)
  end subroutine comphdiff

  ! ---------------------------------------------------------------------------
  !> New: energy only.
  subroutine compe(x, e, stat, errmsg)
    double precision, intent(in) :: x(ndof)
    double precision, intent(out) :: e
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    st = c_legacy_compe(x, int(ndof, c_size_t), e)
    call finish('compe', st, stat, errmsg)
  end subroutine compe

  !> New: number of stored entries (both triangles) of the sparse Hessian; 0 on error.
  function comph_sparse_nnz(stat, errmsg) result(nnz)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int64_t) :: nnz
    integer(c_size_t) :: n
    integer(c_int32_t) :: st
    n = 0
    st = c_legacy_sparse_nnz(n)
    nnz = int(n, c_int64_t)
    call finish('comph_sparse_nnz', st, stat, errmsg)
  end function comph_sparse_nnz

  !> New: sparse exact Hessian in CSC form with 1-based indices: column j holds
  !> rows rowidx(colptr(j):colptr(j+1)-1) with values val(...); nnz = comph_sparse_nnz().
  subroutine comph_sparse(x, colptr, rowidx, val, stat, errmsg)
    double precision, intent(in) :: x(ndof)
    integer(c_int64_t), intent(inout) :: colptr(ndof+1), rowidx(:)
    double precision, intent(inout) :: val(:)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    integer(c_int64_t), allocatable :: cp(:), ri(:)
    real(c_double), allocatable :: vv(:)
    ! Work on contiguous temporaries so that nothing is written unless both calls succeed.
    allocate(cp(ndof+1), ri(size(rowidx)), vv(size(val)))
    st = c_legacy_sparse_pattern(1_c_int32_t, cp, int(ndof+1, c_size_t), ri, &
                                 int(size(rowidx), c_size_t))
    if (st == DSM_OK) st = c_legacy_sparse_values(x, int(ndof, c_size_t), vv, &
                                                  int(size(val), c_size_t))
    if (st == DSM_OK) then
      colptr = cp
      rowidx = ri
      val = vv
    end if
    call finish('comph_sparse', st, stat, errmsg)
  end subroutine comph_sparse

  !> New: Hessian-vector product hp = H(x) p without forming H.
  subroutine hessvec(x, p, hp, stat, errmsg)
    double precision, intent(in) :: x(ndof), p(ndof)
    double precision, intent(out) :: hp(ndof)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    st = c_legacy_hvp(x, int(ndof, c_size_t), p, int(ndof, c_size_t), hp, int(ndof, c_size_t))
    call finish('hessvec', st, stat, errmsg)
  end subroutine hessvec

  !> New: number of elements on their degenerate-geometry guard at x; -1 on error.
  function count_degenerate(x, stat, errmsg) result(n)
    double precision, intent(in) :: x(ndof)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer :: n
    integer(c_size_t) :: c
    integer(c_int32_t) :: st
    c = 0
    st = c_legacy_degenerate_count(x, int(ndof, c_size_t), c)
    n = -1
    if (st == DSM_OK) n = int(c)
    call finish('count_degenerate', st, stat, errmsg)
  end function count_degenerate

  !> New: the current ndof (3*nnode), 0 before init.
  integer function dsm_ndof()
    dsm_ndof = ndof
  end function dsm_ndof

  !> New: frees the model (calls then fail with DSM_NOT_INITIALIZED until the next init).
  subroutine dsm_finalize()
    integer(c_int32_t) :: st
    st = c_legacy_free()
    ndof = 0
  end subroutine dsm_finalize

  !> New: message of the last failed dsm call on this thread ('' after a success).
  function dsm_last_error() result(msg)
    character(len=:), allocatable :: msg
    character(kind=c_char) :: probe(1)
    character(kind=c_char), allocatable :: buf(:)
    integer(c_size_t) :: n
    integer :: i
    n = c_last_error_message(probe, 1_c_size_t)
    allocate(buf(n + 1))
    n = c_last_error_message(buf, n + 1)
    allocate(character(len=n) :: msg)
    do i = 1, int(n)
      msg(i:i) = buf(i)
    end do
  end function dsm_last_error

  ! ---------------------------------------------------------------------------
  !> New: minimises the energy of the current model from x (all DOFs free, no
  !> loads) with method DSM_MIN_LBFGS, DSM_MIN_CG, DSM_MIN_FIRE or DSM_MIN_NEWTON
  !> until max |de/dx| <= gtol or maxit iterations. On success x is the final
  !> point and e its energy; converged (optional) says whether gtol was reached
  !> (reaching maxit is not an error) and iterations (optional) how many were
  !> made. On failure x, e, iterations and converged are not touched.
  subroutine minimize(x, method, gtol, maxit, e, stat, errmsg, iterations, converged)
    double precision, intent(inout) :: x(ndof)
    integer, intent(in) :: method, maxit
    double precision, intent(in) :: gtol
    double precision, intent(inout) :: e
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer, intent(inout), optional :: iterations
    logical, intent(inout), optional :: converged
    type(dsm_min_options) :: opt
    type(dsm_min_result) :: res
    real(c_double), allocatable :: xo(:)
    integer(c_int32_t) :: st
    character(len=40) :: num
    if (maxit < 0) then
      write(num, '(i0)') maxit
      call fail_status('minimize', DSM_INVALID_ARGUMENT, 'maxit = ' // trim(num) // ' must be >= 0', &
                       stat, errmsg)
      return
    end if
    st = c_min_options_default(opt)
    opt%grad_max = gtol
    opt%max_iterations = int(maxit, c_size_t)
    allocate(xo(max(ndof, 1)))
    st = c_legacy_minimize(int(method, c_int32_t), opt, x, int(ndof, c_size_t), xo, res)
    if (st == DSM_OK) then
      x = xo(1:ndof)
      e = res%energy
      if (present(iterations)) iterations = int(res%iterations)
      if (present(converged)) converged = res%converged == 1
    end if
    call finish('minimize', st, stat, errmsg)
  end subroutine minimize

  ! ---------------------------------------------------------------------------
  subroutine finish(entry, st, stat, errmsg)
    character(len=*), intent(in) :: entry
    integer(c_int32_t), intent(in) :: st
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    if (present(errmsg)) then
      if (st == DSM_OK) then
        errmsg = ''
      else
        errmsg = 'dsm: ' // entry // ': ' // dsm_last_error()
      end if
    end if
    if (present(stat)) then
      stat = int(st)
    else if (st /= DSM_OK) then
      write(error_unit, '(a)') 'dsm: ' // entry // ': ' // dsm_last_error()
      flush(error_unit)
      error stop int(st)
    end if
  end subroutine finish

  ! ---------------------------------------------------------------------------
  !> New (interop): the legacy init arrays from a triangle mesh, without MATLAB.
  !> tri(ntriangle,3): 1-based node ids; x(3,nnode): rest coordinates; E, nu, t:
  !> Young's modulus, Poisson's ratio, thickness (S = E t, B = E t**3/(12(1-nu**2))).
  !> Allocates blist(nbond,3), dlist(ndihedral,5), S, r0_ (per bond type), B,
  !> phi0_ (per dihedral type, radians) for `call init(blist, dlist, S, r0_, B,
  !> phi0_, size(x,2))`: one bond per edge, one dihedral per interior edge, r0 and
  !> phi0 measured on x so that x is the stress-free rest state. Optional:
  !> r0_tol / phi0_tol merge types within that tolerance; reorient = .true.
  !> re-orients inconsistently oriented triangles instead of rejecting the mesh.
  !> On failure the outputs are left unallocated.
  subroutine build_topology(tri, x, E, nu, t, blist, dlist, S, r0_, B, phi0_, &
                            r0_tol, phi0_tol, reorient, stat, errmsg)
    integer, intent(in) :: tri(:,:)
    double precision, intent(in) :: x(:,:)
    double precision, intent(in) :: E, nu, t
    integer, allocatable, intent(out) :: blist(:,:), dlist(:,:)
    double precision, allocatable, intent(out) :: S(:), r0_(:), B(:), phi0_(:)
    double precision, intent(in), optional :: r0_tol, phi0_tol
    logical, intent(in), optional :: reorient
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    interface
      integer(c_int32_t) function c_build_topology_sizes(tri, ntri, x, nx, r0_tol, &
          phi0_tol, reorient, nbond, nbond_type, ndihedral, ndihedral_type) &
          bind(C, name='dsm_build_topology_sizes')
        import :: c_int32_t, c_size_t, c_double
        integer(c_int32_t), intent(in) :: tri(*)
        real(c_double), intent(in) :: x(*)
        integer(c_size_t), value :: ntri, nx
        real(c_double), value :: r0_tol, phi0_tol
        integer(c_int32_t), value :: reorient
        integer(c_size_t), intent(inout) :: nbond, nbond_type, ndihedral, ndihedral_type
      end function
      integer(c_int32_t) function c_build_topology(tri, ntri, x, nx, young, poisson, &
          thickness, r0_tol, phi0_tol, reorient, blist, nblist, dlist, ndlist, s, ns, &
          r0, nr0, b, nb, phi0, nphi0) bind(C, name='dsm_build_topology')
        import :: c_int32_t, c_size_t, c_double
        integer(c_int32_t), intent(in) :: tri(*)
        real(c_double), intent(in) :: x(*)
        integer(c_size_t), value :: ntri, nx, nblist, ndlist, ns, nr0, nb, nphi0
        real(c_double), value :: young, poisson, thickness, r0_tol, phi0_tol
        integer(c_int32_t), value :: reorient
        integer(c_int32_t), intent(inout) :: blist(*), dlist(*)
        real(c_double), intent(inout) :: s(*), r0(*), b(*), phi0(*)
      end function
    end interface
    integer(c_int32_t), allocatable :: ct(:,:), bl(:,:), dl(:,:)
    real(c_double), allocatable :: cx(:,:), cs(:), cr0(:), cb(:), cphi0(:)
    integer(c_size_t) :: nbond, nbt, ndih, ndt
    real(c_double) :: rt, pt
    integer(c_int32_t) :: ro, st
    if (size(tri, 2) /= 3 .or. size(x, 1) /= 3) then
      call fail_shape('build_topology', 'tri must be (ntriangle, 3) and x (3, nnode)', stat, errmsg)
      return
    end if
    rt = -1d0
    pt = -1d0
    ro = 0
    if (present(r0_tol)) rt = r0_tol
    if (present(phi0_tol)) pt = phi0_tol
    if (present(reorient)) then
      if (reorient) ro = 1
    end if
    ! Contiguous copies: the caller may pass strided sections.
    allocate(ct(size(tri,1), 3), cx(3, size(x,2)))
    ct = int(tri, c_int32_t)
    cx = x
    nbond = 0
    nbt = 0
    ndih = 0
    ndt = 0
    st = c_build_topology_sizes(ct, int(size(ct), c_size_t), cx, int(size(cx), c_size_t), &
                                rt, pt, ro, nbond, nbt, ndih, ndt)
    if (st == DSM_OK) then
      allocate(bl(nbond, 3), dl(ndih, 5), cs(nbt), cr0(nbt), cb(ndt), cphi0(ndt))
      st = c_build_topology(ct, int(size(ct), c_size_t), cx, int(size(cx), c_size_t), &
                            real(E, c_double), real(nu, c_double), real(t, c_double), rt, pt, ro, &
                            bl, int(size(bl), c_size_t), dl, int(size(dl), c_size_t), &
                            cs, nbt, cr0, nbt, cb, ndt, cphi0, ndt)
    end if
    if (st == DSM_OK) then
      allocate(blist(nbond, 3), dlist(ndih, 5), S(nbt), r0_(nbt), B(ndt), phi0_(ndt))
      blist = int(bl)
      dlist = int(dl)
      S = cs
      r0_ = cr0
      B = cb
      phi0_ = cphi0
    end if
    call finish('build_topology', st, stat, errmsg)
  end subroutine build_topology

  !> A shape error found on the Fortran side (no C call made): same reporting as `finish`.
  subroutine fail_shape(entry, msg, stat, errmsg)
    character(len=*), intent(in) :: entry, msg
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    if (present(errmsg)) errmsg = 'dsm: ' // entry // ': ' // msg
    if (present(stat)) then
      stat = DSM_SHAPE_MISMATCH
    else
      write(error_unit, '(a)') 'dsm: ' // entry // ': ' // msg
      flush(error_unit)
      error stop DSM_SHAPE_MISMATCH
    end if
  end subroutine fail_shape

  !> An error found on the Fortran side (no C call made): same reporting as `finish`.
  subroutine fail_status(entry, st, msg, stat, errmsg)
    character(len=*), intent(in) :: entry, msg
    integer, intent(in) :: st
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    if (present(errmsg)) errmsg = 'dsm: ' // entry // ': ' // msg
    if (present(stat)) then
      stat = st
    else
      write(error_unit, '(a)') 'dsm: ' // entry // ': ' // msg
      flush(error_unit)
      error stop st
    end if
  end subroutine fail_status

end module dsm
