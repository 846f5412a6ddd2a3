! dsm.f90 -- drop-in replacement for the thesis's Fortran module `dsm`
! (Appendix B), on top of the C ABI of the Rust library (include/dsm.h).
!
! Like the thesis's module, it exports exactly four procedures and nothing else,
! so a legacy program keeps every other name (minimize, build_topology, ndof, ks,
! ...) for itself:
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
! Threads: `init` reads the environment variable DSM_NUM_THREADS (default 1, 0 = all
! cores); compev, comph and comphdiff then use that many threads. Results for a given
! thread count are deterministic.
!
! New capabilities (energy only, sparse Hessian, Hessian-vector products, minimizers,
! the topology builder, status constants, ...) are in `module dsm_ext`
! (fortran/dsm_ext.f90), which works on the model that `init` built.
module dsm
  use dsm_bind
  implicit none
  private

  public :: init, compev, comph, comphdiff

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
    character(len=24) :: num, lim
    ! ndof = 3*nnode must fit the default integer of the explicit-shape dummies
    ! (compared in double precision, where 3*nnode cannot overflow).
    if (3d0 * nnode > huge(nnode)) then
      write(num, '(i0)') nnode
      write(lim, '(i0)') huge(nnode)
      call fail_status('init', DSM_INVALID_ARGUMENT, 'nnode = ' // trim(num) // &
        ' is too large: ndof = 3*nnode overflows the default integer (huge = ' // &
        trim(lim) // ')', stat, errmsg)
      return
    end if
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
    if (st == DSM_OK) legacy_ndof = 3 * nnode
    call finish('init', st, stat, errmsg)
  end subroutine init

  ! ---------------------------------------------------------------------------
  !> Energy e and gradient v = de/dx at x; x(3*i-2:3*i) are node i's coordinates.
  subroutine compev(x, e, v, stat, errmsg)
    double precision, intent(in) :: x(legacy_ndof)
    double precision, intent(out) :: e, v(legacy_ndof)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    st = c_legacy_compev(x, int(legacy_ndof, c_size_t), e, v, int(legacy_ndof, c_size_t))
    call finish('compev', st, stat, errmsg)
  end subroutine compev

  ! ---------------------------------------------------------------------------
  !> Exact Hessian h(i,j) = d2e/dxi dxj at x (finite on degenerate elements).
  subroutine comph(x, h, stat, errmsg)
    double precision, intent(in) :: x(legacy_ndof)
    double precision, intent(out) :: h(legacy_ndof, legacy_ndof)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    st = c_legacy_comph(x, int(legacy_ndof, c_size_t), h, int(legacy_ndof, c_size_t)**2)
    call finish('comph', st, stat, errmsg)
  end subroutine comph

  ! ---------------------------------------------------------------------------
  !> Hessian by central differences of compev, eps0 = 1d-5:
  !> h(:,i) = (v(x+eps0 e_i) - v(x-eps0 e_i))/(2 eps0).
  subroutine comphdiff(x, h, stat, errmsg)
    double precision, intent(in) :: x(legacy_ndof)
    double precision, intent(out) :: h(legacy_ndof, legacy_ndof)
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    integer(c_int32_t) :: st
    st = c_legacy_comphdiff(x, int(legacy_ndof, c_size_t), h, int(legacy_ndof, c_size_t)**2)
    call finish('comphdiff', st, stat, errmsg)
  end subroutine comphdiff

end module dsm
