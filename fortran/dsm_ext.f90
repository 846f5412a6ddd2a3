! dsm_ext.f90 -- what dsm offers beyond the thesis's four procedures, for new code.
!
! `module dsm` (fortran/dsm.f90) keeps exactly the thesis's init, compev, comph and
! comphdiff; everything new is here, working on the same global model that `init`
! built. New programs say
!     use dsm        ! init, compev, comph, comphdiff
!     use dsm_ext    ! the rest
! Every procedure takes optional trailing `stat` and `errmsg` with the same meaning
! as in module dsm (without `stat`, a failure prints "dsm: <entry>: <message>" to
! stderr and stops; with it, the status is returned and no output is touched).
!
!   compe(x, e)                       energy only
!   comph_sparse_nnz()                stored entries of the sparse Hessian
!   comph_sparse(x, colptr, rowidx, val)  sparse exact Hessian, CSC, 1-based
!   hessvec(x, p, hp)                 Hessian-vector product
!   count_degenerate(x)               elements on their degenerate-geometry guard
!   dsm_ndof()                        3*nnode of the current model (0 before init)
!   dsm_threads()                     threads the model evaluates with (DSM_NUM_THREADS)
!   dsm_finalize()                    frees the model
!   dsm_last_error()                  message of the last failed call
!   minimize(x, method, gtol, maxit, e)   L-BFGS / CG / FIRE / Newton, all DOFs free
!   build_topology(tri, x, E, nu, t, blist, dlist, S, r0_, B, phi0_)  init arrays from a mesh
!   DSM_OK, DSM_INVALID_ARGUMENT, ... (status codes), DSM_MIN_LBFGS, ... (methods)
! x(ndof) etc. are explicit-shape with ndof = 3*nnode, as in module dsm.
module dsm_ext
  use dsm_bind
  implicit none
  private

  public :: compe, comph_sparse_nnz, comph_sparse, hessvec, count_degenerate
  public :: dsm_ndof, dsm_threads, dsm_finalize, dsm_last_error
  public :: minimize
  public :: build_topology
  public :: DSM_OK, DSM_INVALID_ARGUMENT, DSM_SHAPE_MISMATCH, DSM_NON_FINITE, &
    DSM_NOT_INITIALIZED, DSM_NULL_POINTER, DSM_NUMERICAL_FAILURE, DSM_BUFFER_TOO_SMALL, &
    DSM_OUT_OF_MEMORY, DSM_IO, DSM_INTERNAL
  public :: DSM_MIN_LBFGS, DSM_MIN_CG, DSM_MIN_FIRE, DSM_MIN_NEWTON

contains

  ! ---------------------------------------------------------------------------
  !> Energy only.
  subroutine compe(x, e, stat, errmsg)
    double precision, intent(in) :: x(legacy_ndof)
    double precision, intent(out) :: e
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    st = c_legacy_compe(x, int(legacy_ndof, c_size_t), e)
    call finish('compe', st, stat, errmsg)
  end subroutine compe

  !> number of stored entries (both triangles) of the sparse Hessian; 0 on error.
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

  !> sparse exact Hessian in CSC form with 1-based indices: column j holds
  !> rows rowidx(colptr(j):colptr(j+1)-1) with values val(...); nnz = comph_sparse_nnz().
  subroutine comph_sparse(x, colptr, rowidx, val, stat, errmsg)
    double precision, intent(in) :: x(legacy_ndof)
    integer(c_int64_t), intent(inout) :: colptr(legacy_ndof+1), rowidx(:)
    double precision, intent(inout) :: val(:)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    integer(c_int64_t), allocatable :: cp(:), ri(:)
    real(c_double), allocatable :: vv(:)
    ! Work on contiguous temporaries so that nothing is written unless both calls succeed.
    allocate(cp(legacy_ndof+1), ri(size(rowidx)), vv(size(val)))
    st = c_legacy_sparse_pattern(1_c_int32_t, cp, int(legacy_ndof+1, c_size_t), ri, &
                                 int(size(rowidx), c_size_t))
    if (st == DSM_OK) st = c_legacy_sparse_values(x, int(legacy_ndof, c_size_t), vv, &
                                                  int(size(val), c_size_t))
    if (st == DSM_OK) then
      colptr = cp
      rowidx = ri
      val = vv
    end if
    call finish('comph_sparse', st, stat, errmsg)
  end subroutine comph_sparse

  !> Hessian-vector product hp = H(x) p without forming H.
  subroutine hessvec(x, p, hp, stat, errmsg)
    double precision, intent(in) :: x(legacy_ndof), p(legacy_ndof)
    double precision, intent(out) :: hp(legacy_ndof)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    st = c_legacy_hvp(x, int(legacy_ndof, c_size_t), p, int(legacy_ndof, c_size_t), hp, &
                      int(legacy_ndof, c_size_t))
    call finish('hessvec', st, stat, errmsg)
  end subroutine hessvec

  !> number of elements on their degenerate-geometry guard at x; -1 on error.
  function count_degenerate(x, stat, errmsg) result(n)
    double precision, intent(in) :: x(legacy_ndof)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer :: n
    integer(c_size_t) :: c
    integer(c_int32_t) :: st
    c = 0
    st = c_legacy_degenerate_count(x, int(legacy_ndof, c_size_t), c)
    n = -1
    if (st == DSM_OK) n = int(c)
    call finish('count_degenerate', st, stat, errmsg)
  end function count_degenerate

  !> The current ndof (3*nnode), 0 before init.
  integer function dsm_ndof()
    dsm_ndof = legacy_ndof
  end function dsm_ndof

  !> frees the model (calls then fail with DSM_NOT_INITIALIZED until the next init).
  subroutine dsm_finalize()
    integer(c_int32_t) :: st
    st = c_legacy_free()
    legacy_ndof = 0
  end subroutine dsm_finalize

  !> Message of the last failed dsm call on this thread ('' after a success).
  function dsm_last_error() result(msg)
    character(len=:), allocatable :: msg
    msg = last_error()
  end function dsm_last_error

  !> Number of threads the global model evaluates with (set by DSM_NUM_THREADS
  !> when `init` ran; 1 by default); -1 on error (e.g. before init).
  function dsm_threads(stat, errmsg) result(n)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer :: n
    integer(c_size_t) :: c
    integer(c_int32_t) :: st
    c = 0
    st = c_legacy_threads(c)
    n = -1
    if (st == DSM_OK) n = int(c)
    call finish('dsm_threads', st, stat, errmsg)
  end function dsm_threads

  ! ---------------------------------------------------------------------------
  !> minimises the energy of the current model from x (all DOFs free, no
  !> loads) with method DSM_MIN_LBFGS, DSM_MIN_CG, DSM_MIN_FIRE or DSM_MIN_NEWTON
  !> until max |de/dx| <= gtol or maxit iterations. On success x is the final
  !> point and e its energy; converged (optional) says whether gtol was reached
  !> (reaching maxit is not an error) and iterations (optional) how many were
  !> made. On failure x, e, iterations and converged are not touched.
  subroutine minimize(x, method, gtol, maxit, e, stat, errmsg, iterations, converged)
    double precision, intent(inout) :: x(legacy_ndof)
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
    allocate(xo(max(legacy_ndof, 1)))
    st = c_legacy_minimize(int(method, c_int32_t), opt, x, int(legacy_ndof, c_size_t), xo, res)
    if (st == DSM_OK) then
      x = xo(1:legacy_ndof)
      e = res%energy
      if (present(iterations)) iterations = int(res%iterations)
      if (present(converged)) converged = res%converged == 1
    end if
    call finish('minimize', st, stat, errmsg)
  end subroutine minimize

  ! ---------------------------------------------------------------------------
  !> The legacy init arrays from a triangle mesh, without MATLAB.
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
      call fail_status('build_topology', DSM_SHAPE_MISMATCH, &
                       'tri must be (ntriangle, 3) and x (3, nnode)', stat, errmsg)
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

end module dsm_ext
