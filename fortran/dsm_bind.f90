! dsm_bind.f90 -- the C glue shared by `module dsm` (fortran/dsm.f90, the thesis's
! four procedures) and `module dsm_ext` (fortran/dsm_ext.f90, everything new).
!
! Not for user code: it holds the bind(C) interface block for include/dsm.h, the
! module-wide ndof of the global model, and the error reporting of both modules.
! Both modules `use` it under a `private` default, so none of its names reach a
! program that says `use dsm` (or `use dsm_ext`), except the status constants,
! which dsm_ext re-exports on purpose. Its .mod file is installed next to dsm.mod
! because some compilers (flang) read it when compiling `use dsm`.
module dsm_bind
  use, intrinsic :: iso_c_binding, only: c_int32_t, c_int64_t, c_size_t, c_double, c_char
  use, intrinsic :: iso_fortran_env, only: error_unit
  implicit none
  private
  public :: c_int32_t, c_int64_t, c_size_t, c_double, c_char

  !> Status codes (include/dsm.h DsmStatus).
  integer, parameter, public :: DSM_OK = 0, DSM_INVALID_ARGUMENT = 1, &
    DSM_SHAPE_MISMATCH = 2, DSM_NON_FINITE = 3, DSM_NOT_INITIALIZED = 4, &
    DSM_NULL_POINTER = 5, DSM_NUMERICAL_FAILURE = 6, DSM_BUFFER_TOO_SMALL = 7, &
    DSM_OUT_OF_MEMORY = 8, DSM_IO = 9, DSM_INTERNAL = 99
  !> Minimizers of dsm_ext's `minimize` (dsm.h DSM_MIN_*).
  integer, parameter, public :: DSM_MIN_LBFGS = 0, DSM_MIN_CG = 1, DSM_MIN_FIRE = 2, &
    DSM_MIN_NEWTON = 3

  !> C layout of DsmMinOptions / DsmMinResult (include/dsm.h).
  type, bind(C), public :: dsm_min_options
    real(c_double) :: grad_max, grad_norm, energy_change
    integer(c_size_t) :: max_iterations, max_evaluations, memory
    real(c_double) :: max_step
  end type
  type, bind(C), public :: dsm_min_result
    real(c_double) :: energy, grad_max, grad_norm
    integer(c_size_t) :: iterations, evaluations
    integer(c_int32_t) :: reason, converged
  end type

  !> Degrees of freedom of the global model (3*nnode); 0 before init. The
  !> explicit-shape dummies x(ndof), v(ndof), h(ndof,ndof) of both modules use it.
  integer, public :: legacy_ndof = 0

  public :: c_legacy_init, c_legacy_free, c_legacy_compe, c_legacy_compev, c_legacy_comph
  public :: c_legacy_comphdiff, c_legacy_sparse_nnz, c_legacy_sparse_pattern
  public :: c_legacy_sparse_values, c_legacy_hvp, c_legacy_degenerate_count
  public :: c_min_options_default, c_legacy_minimize, c_legacy_threads, c_last_error_message
  public :: finish, fail_status, last_error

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

    integer(c_int32_t) function c_legacy_threads(n) bind(C, name='dsm_legacy_threads')
      import :: c_int32_t, c_size_t
      integer(c_size_t), intent(inout) :: n
    end function

    integer(c_size_t) function c_last_error_message(buf, len) &
        bind(C, name='dsm_last_error_message')
      import :: c_size_t, c_char
      character(kind=c_char), intent(inout) :: buf(*)
      integer(c_size_t), value :: len
    end function
  end interface

contains

  !> Message of the last failed dsm call on this thread ('' after a success).
  function last_error() result(msg)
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
  end function last_error

  !> Reports the status st of a C call made by `entry`: without `stat`, a failure
  !> prints "dsm: <entry>: <message>" to stderr and stops with `error stop st`;
  !> with `stat`, st is returned and `errmsg` (if present) gets the message
  !> (blank on success).
  subroutine finish(entry, st, stat, errmsg)
    character(len=*), intent(in) :: entry
    integer(c_int32_t), intent(in) :: st
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    if (st == DSM_OK) then
      call report(entry, DSM_OK, '', stat, errmsg)
    else
      call report(entry, int(st), last_error(), stat, errmsg)
    end if
  end subroutine finish

  !> An error found on the Fortran side (no C call made): same reporting as `finish`.
  subroutine fail_status(entry, st, msg, stat, errmsg)
    character(len=*), intent(in) :: entry, msg
    integer, intent(in) :: st
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    call report(entry, st, msg, stat, errmsg)
  end subroutine fail_status

  subroutine report(entry, st, msg, stat, errmsg)
    character(len=*), intent(in) :: entry, msg
    integer, intent(in) :: st
    integer, intent(out), optional :: stat
    character(len=*), intent(out), optional :: errmsg
    if (present(errmsg)) then
      if (st == DSM_OK) then
        errmsg = ''
      else
        errmsg = 'dsm: ' // entry // ': ' // msg
      end if
    end if
    if (present(stat)) then
      stat = st
    else if (st /= DSM_OK) then
      write(error_unit, '(a)') 'dsm: ' // entry // ': ' // msg
      flush(error_unit)
      error stop st
    end if
  end subroutine report

end module dsm_bind
