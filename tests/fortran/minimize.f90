! The Fortran `minimize` on the legacy global model (all DOFs free), every method.
! Oracles (no value produced by dsm): the model is built by build_topology with the
! mesh as its stress-free rest state, so the minimum energy is 0 and the minimiser
! is the rest shape up to a rigid motion: every node-to-node distance must equal
! its rest value (to 1d-5: gtol / smallest bending stiffness ~1d-2); the gradient
! is rechecked with compev. gtol = 1d-7: CG on this free-floating network stops
! at the rounding limit (line search fails) near max |v| = 2d-8. Plus: maxit reached is not
! an error, and bad input gives the exact stat / errmsg with outputs untouched.
! Exit 1 on any failure.
program minimize_test
  use dsm
  use dsm_ext
  use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan
  implicit none
  integer, parameter :: dp = kind(1d0), n = 3, nnode = n * n
  integer, allocatable :: blist(:,:), dlist(:,:)
  real(dp), allocatable :: S(:), r0(:), B(:), phi0(:)
  integer :: tri(2 * (n - 1)**2, 3), i, j, k, m, st, it, nfail = 0
  real(dp) :: xr(3, nnode), x(3, nnode), v(3, nnode), e, dmax, nan
  logical :: conv
  character(len=200) :: msg
  integer, parameter :: methods(4) = [DSM_MIN_LBFGS, DSM_MIN_CG, DSM_MIN_FIRE, DSM_MIN_NEWTON]

  nan = ieee_value(nan, ieee_quiet_nan)
  ! a 3 x 3 grid on the paraboloid z = 0.1 (x^2 + y^2), two triangles per cell
  do j = 1, n
    do i = 1, n
      k = i + n * (j - 1)
      xr(:, k) = [real(i - 2, dp), real(j - 2, dp), 0.1_dp * ((i - 2)**2 + (j - 2)**2)]
    end do
  end do
  m = 0
  do j = 1, n - 1
    do i = 1, n - 1
      k = i + n * (j - 1)
      m = m + 1
      tri(m, :) = [k, k + 1, k + n + 1]
      m = m + 1
      tri(m, :) = [k, k + n + 1, k + n]
    end do
  end do
  call build_topology(tri, xr, 1000.0_dp, 0.3_dp, 0.05_dp, blist, dlist, S, r0, B, phi0)
  call init(blist, dlist, S, r0, B, phi0, nnode)
  ! (init copied them; freed here so valgrind sees no main-program leftovers)
  deallocate(blist, dlist, S, r0, B, phi0)

  do m = 1, 4
    do k = 1, nnode
      x(:, k) = xr(:, k) + 0.05_dp * [sin(1.3_dp * k), cos(0.7_dp * k), sin(2.1_dp * k)]
    end do
    call minimize(x, methods(m), 1d-7, 100000, e, stat=st, errmsg=msg, iterations=it, converged=conv)
    call check(st == DSM_OK .and. conv, 'method converged: ' // trim(msg))
    call compev(x, e, v)
    call check(maxval(abs(v)) <= 1d-7, 'compev gradient at the minimiser')
    call check(e <= 1d-12, 'zero energy at the rest shape')
    dmax = 0
    do j = 1, nnode
      do i = 1, nnode
        dmax = max(dmax, abs(norm2(x(:, i) - x(:, j)) - norm2(xr(:, i) - xr(:, j))))
      end do
    end do
    call check(dmax <= 1d-5, 'rest shape up to a rigid motion')
    write(*, '(a,i0,a,i0,a,es9.2,a,es9.2,a,es9.2)') 'method ', methods(m), ': ', it, &
      ' iterations, energy ', e, ', max distance error ', dmax, ', max |v| ', maxval(abs(v))
  end do

  ! the iteration limit is not an error
  x = xr
  x(3, 5) = x(3, 5) + 0.1_dp
  call minimize(x, DSM_MIN_LBFGS, 1d-12, 2, e, stat=st, iterations=it, converged=conv)
  call check(st == DSM_OK .and. .not. conv .and. it == 2, 'maxit reached, no error')

  ! bad input: exact stat and message; x and e untouched
  x = xr
  e = -777
  call minimize(x, 7, 1d-8, 10, e, stat=st, errmsg=msg)
  call expect(st, DSM_INVALID_ARGUMENT, msg, 'dsm: minimize: method = 7 is not a minimizer ' // &
    '(0 = DSM_MIN_LBFGS, 1 = DSM_MIN_CG, 2 = DSM_MIN_FIRE, 3 = DSM_MIN_NEWTON)')
  call minimize(x, DSM_MIN_CG, -1d0, 10, e, stat=st, errmsg=msg)
  call expect(st, DSM_INVALID_ARGUMENT, msg, 'dsm: minimize: opt->grad_max = -1 must be finite and >= 0')
  call minimize(x, DSM_MIN_CG, 1d-8, -3, e, stat=st, errmsg=msg)
  call expect(st, DSM_INVALID_ARGUMENT, msg, 'dsm: minimize: maxit = -3 must be >= 0')
  x(2, 1) = nan
  call minimize(x, DSM_MIN_NEWTON, 1d-8, 10, e, stat=st, errmsg=msg)
  call expect(st, DSM_NON_FINITE, msg, 'dsm: minimize: x(2) = NaN is not finite')
  x(2, 1) = xr(2, 1)
  call check(all(x == xr) .and. e == -777, 'outputs untouched on failure')
  call dsm_finalize()
  call minimize(x, DSM_MIN_LBFGS, 1d-8, 10, e, stat=st, errmsg=msg)
  call expect(st, DSM_NOT_INITIALIZED, msg, 'dsm: minimize: no model: call init (C: dsm_legacy_init) first')

  if (nfail > 0) then
    write(*, '(a,i0,a)') 'minimize: ', nfail, ' check(s) failed'
    stop 1
  end if
  write(*, '(a)') 'minimize: all checks passed'

contains
  subroutine check(ok, what)
    logical, intent(in) :: ok
    character(len=*), intent(in) :: what
    if (.not. ok) then
      nfail = nfail + 1
      write(*, '(a,a)') 'FAIL: ', what
    end if
  end subroutine check
  subroutine expect(got, want, gotmsg, wantmsg)
    integer, intent(in) :: got, want
    character(len=*), intent(in) :: gotmsg, wantmsg
    if (got /= want .or. trim(gotmsg) /= wantmsg) then
      nfail = nfail + 1
      write(*, '(a,i0,a,i0,a)') 'FAIL: stat = ', got, ' (expected ', want, ')'
      write(*, '(a)') '  errmsg   = "'//trim(gotmsg)//'"', '  expected = "'//wantmsg//'"'
    end if
  end subroutine expect
end program minimize_test
