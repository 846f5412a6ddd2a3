! Bad input through the Fortran module with the optional stat/errmsg arguments:
! the exact status and message for every bad input of issue 2, and the outputs
! untouched (filled with a sentinel first). Also: zero bonds / zero dihedrals
! are legal (values from the bond formula by hand), a failed init keeps the
! previous model. Exit 1 on any failure.
program bad_stat
  use dsm
  use dsm_ext, only: compe, dsm_ndof, dsm_finalize, dsm_last_error, DSM_OK, &
    DSM_INVALID_ARGUMENT, DSM_SHAPE_MISMATCH, DSM_NON_FINITE, DSM_NOT_INITIALIZED
  use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan, ieee_positive_inf
  implicit none
  integer, parameter :: dp = kind(1d0)
  real(dp), parameter :: sent = -777.0_dp
  integer :: nfail = 0, st
  character(len=200) :: msg
  integer :: bl(5,3), dl(1,5), big(10,6), b4(5,4), d4(1,4), bl0(0,3), dl0(0,5)
  real(dp) :: s(2), r0(2), b(1), phi0(1), x(12), e, v(12), h(12,12), x2(3,2), v2(3,2)
  real(dp) :: nan, inf

  nan = ieee_value(nan, ieee_quiet_nan)
  inf = ieee_value(inf, ieee_positive_inf)
  ! 4 nodes: bonds 1-2, 1-3, 2-3, 2-4, 3-4 (types 1,2,1,2,1), one hinge (1,2,3,4)
  bl = reshape([1, 1, 2, 2, 3,  2, 3, 3, 4, 4,  1, 2, 1, 2, 1], [5, 3])
  dl = reshape([1, 2, 3, 4, 1], [1, 5])
  s = [2.0_dp, 3.0_dp]
  r0 = [1.0_dp, 1.2_dp]
  b = [0.5_dp]
  phi0 = [0.1_dp]
  x = [0.0_dp, 1.0_dp, 0.1_dp,  0.0_dp, 0.0_dp, 0.0_dp,  1.0_dp, 0.0_dp, 0.0_dp,  1.1_dp, 0.9_dp, 0.3_dp]

  ! --- calls before init
  call fill()
  call compev(x, e, v, stat=st, errmsg=msg)
  call expect(st, DSM_NOT_INITIALIZED, msg, 'dsm: compev: no model: call init (C: dsm_legacy_init) first')
  call untouched('compev before init')
  call comph(x, h, stat=st, errmsg=msg)
  call expect(st, DSM_NOT_INITIALIZED, msg, 'dsm: comph: no model: call init (C: dsm_legacy_init) first')
  call comphdiff(x, h, stat=st, errmsg=msg)
  call expect(st, DSM_NOT_INITIALIZED, msg, 'dsm: comphdiff: no model: call init (C: dsm_legacy_init) first')
  call compe(x, e, stat=st, errmsg=msg)
  call expect(st, DSM_NOT_INITIALIZED, msg, 'dsm: compe: no model: call init (C: dsm_legacy_init) first')
  call untouched('comph/comphdiff/compe before init')

  ! --- node id outside 1..nnode, given through a non-contiguous section:
  ! big(1:9:2, 2:4) is blist; its entry (2,1) is big(3,2).
  big = 0
  big(1:9:2, 2:4) = bl
  big(3, 2) = 9
  call init(big(1:9:2, 2:4), dl, s, r0, b, phi0, 4, stat=st, errmsg=msg)
  call expect(st, DSM_INVALID_ARGUMENT, msg, 'dsm: init: blist(2,1) = 9 is outside 1..nnode = 4')
  dl(1, 4) = 0
  call init(bl, dl, s, r0, b, phi0, 4, stat=st, errmsg=msg)
  call expect(st, DSM_INVALID_ARGUMENT, msg, 'dsm: init: dlist(1,4) = 0 is outside 1..nnode = 4')
  dl(1, 4) = 4
  ! --- type id outside the parameter arrays
  bl(3, 3) = 3
  call init(bl, dl, s, r0, b, phi0, 4, stat=st, errmsg=msg)
  call expect(st, DSM_INVALID_ARGUMENT, msg, 'dsm: init: blist(3,3) = 3 is not a type: size(S) = 2')
  bl(3, 3) = 1
  dl(1, 5) = 2
  call init(bl, dl, s, r0, b, phi0, 4, stat=st, errmsg=msg)
  call expect(st, DSM_INVALID_ARGUMENT, msg, 'dsm: init: dlist(1,5) = 2 is not a type: size(B) = 1')
  dl(1, 5) = 1
  ! --- size(S) /= size(r0_)
  call init(bl, dl, s, r0(1:1), b, phi0, 4, stat=st, errmsg=msg)
  call expect(st, DSM_SHAPE_MISMATCH, msg, &
    'dsm: init: size(S) = 2 but size(r0_) = 1; they must match (one entry per type)')
  ! --- size(blist,2) /= 3, size(dlist,2) /= 5
  b4 = 1
  call init(b4, dl, s, r0, b, phi0, 4, stat=st, errmsg=msg)
  call expect(st, DSM_SHAPE_MISMATCH, msg, 'dsm: init: size(blist, 2) = 4, expected 3')
  d4 = 1
  call init(bl, d4, s, r0, b, phi0, 4, stat=st, errmsg=msg)
  call expect(st, DSM_SHAPE_MISMATCH, msg, 'dsm: init: size(dlist, 2) = 4, expected 5')
  ! --- nnode <= 0
  call init(bl, dl, s, r0, b, phi0, 0, stat=st, errmsg=msg)
  call expect(st, DSM_INVALID_ARGUMENT, msg, 'dsm: init: nnode = 0 must be positive')
  call init(bl, dl, s, r0, b, phi0, -2, stat=st, errmsg=msg)
  call expect(st, DSM_INVALID_ARGUMENT, msg, 'dsm: init: nnode = -2 must be positive')
  ! ndof = 3*nnode must fit the default integer of x(ndof), v(ndof), h(ndof,ndof)
  call init(bl, dl, s, r0, b, phi0, huge(0) / 3 + 1, stat=st, errmsg=msg)
  call expect(st, DSM_INVALID_ARGUMENT, msg, 'dsm: init: nnode = 715827883 is too large: ' // &
    'ndof = 3*nnode overflows the default integer (huge = 2147483647)')
  ! --- non-finite parameters
  s(2) = nan
  call init(bl, dl, s, r0, b, phi0, 4, stat=st, errmsg=msg)
  call expect(st, DSM_NON_FINITE, msg, 'dsm: init: S(2) = NaN is not finite')
  s(2) = 3.0_dp
  phi0(1) = inf
  call init(bl, dl, s, r0, b, phi0, 4, stat=st, errmsg=msg)
  call expect(st, DSM_NON_FINITE, msg, 'dsm: init: phi0_(1) = inf is not finite')
  phi0(1) = 0.1_dp
  call check(dsm_ndof() == 0, 'failed inits left ndof = 0')

  ! --- a good init, then non-finite coordinates
  call init(bl, dl, s, r0, b, phi0, 4, stat=st, errmsg=msg)
  call expect(st, DSM_OK, msg, '')
  call check(dsm_ndof() == 12, 'ndof = 12')
  x(5) = nan
  call fill()
  call compev(x, e, v, stat=st, errmsg=msg)
  call expect(st, DSM_NON_FINITE, msg, 'dsm: compev: x(5) = NaN is not finite')
  call comph(x, h, stat=st, errmsg=msg)
  call expect(st, DSM_NON_FINITE, msg, 'dsm: comph: x(5) = NaN is not finite')
  x(5) = -inf
  call comphdiff(x, h, stat=st)
  call check(st == DSM_NON_FINITE, 'comphdiff stat without errmsg')
  call check(dsm_last_error() == 'x(5) = -inf is not finite', 'dsm_last_error: '//dsm_last_error())
  call untouched('non-finite x')
  x(5) = 0.0_dp
  call compev(x, e, v, stat=st, errmsg=msg)
  call expect(st, DSM_OK, msg, '')
  call check(e /= sent .and. all(v /= sent), 'compev wrote its outputs on success')

  ! --- a failed re-init keeps the previous model
  call init(bl, dl, s, r0, b, phi0, 0, stat=st)
  call check(st == DSM_INVALID_ARGUMENT .and. dsm_ndof() == 12, 'failed re-init keeps the model')
  call compev(x, e, v, stat=st)
  call check(st == DSM_OK, 'compev after failed re-init')

  ! --- zero dihedrals: one bond (1,2), S = 4, r0 = 1.5 at distance 2:
  ! E = S sqrt(3)/4 (2 - 1.5)^2 = sqrt(3)/4, dE/dx2 = 2 ks (r - r0) = sqrt(3).
  x2 = reshape([0.0_dp, 0.0_dp, 0.0_dp, 2.0_dp, 0.0_dp, 0.0_dp], [3, 2])
  call init(reshape([1, 2, 1], [1, 3]), dl0, [4.0_dp], [1.5_dp], b(1:0), phi0(1:0), 2, stat=st, errmsg=msg)
  call expect(st, DSM_OK, msg, '')
  call compev(x2, e, v2)
  call check(abs(e - sqrt(3.0_dp)/4) < 1e-15_dp, 'zero dihedrals: energy')
  call check(abs(v2(1,2) - sqrt(3.0_dp)) < 1e-15_dp .and. abs(v2(1,1) + sqrt(3.0_dp)) < 1e-15_dp &
             .and. all(v2(2:3,:) == 0), 'zero dihedrals: gradient')
  ! --- zero bonds and zero dihedrals: energy 0
  call init(bl0, dl0, s(1:0), r0(1:0), b(1:0), phi0(1:0), 2, stat=st, errmsg=msg)
  call expect(st, DSM_OK, msg, '')
  call compev(x2, e, v2)
  call check(e == 0 .and. all(v2 == 0), 'empty model: zero energy and gradient')
  ! --- zero bonds, one hinge: E = B 2/sqrt(3) (1 + cos(phi - phi0)) at a flat hinge
  ! (phi = pi) with phi0 = 0 is 0
  x = [0.0_dp, 1.0_dp, 0.0_dp,  0.0_dp, 0.0_dp, 0.0_dp,  1.0_dp, 0.0_dp, 0.0_dp,  1.0_dp, -1.0_dp, 0.0_dp]
  call init(bl0, dl, s(1:0), r0(1:0), b, [0.0_dp], 4, stat=st, errmsg=msg)
  call expect(st, DSM_OK, msg, '')
  call compev(x, e, v)
  call check(abs(e) < 1e-15_dp, 'zero bonds: flat hinge at rest')

  call dsm_finalize()
  call compev(x, e, v, stat=st)
  call check(st == DSM_NOT_INITIALIZED, 'after dsm_finalize')
  if (nfail > 0) then
    write(*, '(a,i0,a)') 'bad_stat: ', nfail, ' check(s) failed'
    stop 1
  end if
  write(*, '(a)') 'bad_stat: all checks passed'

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
  subroutine fill()
    e = sent
    v = sent
    h = sent
  end subroutine fill
  subroutine untouched(what)
    character(len=*), intent(in) :: what
    call check(e == sent .and. all(v == sent) .and. all(h == sent), 'outputs touched: '//what)
  end subroutine untouched
end program bad_stat
