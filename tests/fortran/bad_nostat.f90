! Bad input without stat: each case (first argument) must print
! "dsm: <entry>: <message>" to stderr and stop with a nonzero code.
! tests/fortran/run.sh runs every case and checks exit code and stderr.
program bad_nostat
  use dsm
  implicit none
  integer, parameter :: dp = kind(1d0)
  character(len=32) :: which
  integer :: bl(5,3), dl(1,5), b4(5,4)
  real(dp) :: s(2), r0(2), x(12), e, v(12), h(12,12), zero

  bl = reshape([1, 1, 2, 2, 3,  2, 3, 3, 4, 4,  1, 2, 1, 2, 1], [5, 3])
  dl = reshape([1, 2, 3, 4, 1], [1, 5])
  s = [2.0_dp, 3.0_dp]
  r0 = [1.0_dp, 1.2_dp]
  x = 0.5_dp
  zero = 0.0_dp
  b4 = 1
  call get_command_argument(1, which)
  select case (trim(which))
  case ('before_init')
    call compev(x, e, v)
  case ('node')
    bl(2, 1) = 9
    call init(bl, dl, s, r0, [0.5_dp], [0.0_dp], 4)
  case ('type')
    bl(3, 3) = 3
    call init(bl, dl, s, r0, [0.5_dp], [0.0_dp], 4)
  case ('sizes')
    call init(bl, dl, s, r0(1:1), [0.5_dp], [0.0_dp], 4)
  case ('blist_cols')
    call init(b4, dl, s, r0, [0.5_dp], [0.0_dp], 4)
  case ('nnode')
    call init(bl, dl, s, r0, [0.5_dp], [0.0_dp], 0)
  case ('nnode_overflow')
    call init(bl, dl, s, r0, [0.5_dp], [0.0_dp], 800000000)
  case ('nan_x')
    call init(bl, dl, s, r0, [0.5_dp], [0.0_dp], 4)
    x(7) = zero / zero
    call comph(x, h)
  case default
    write(*, '(a)') 'unknown case '//trim(which)
    stop 2
  end select
  write(*, '(a)') 'bad_nostat: the bad call returned; it should have stopped'
  stop 0
end program bad_nostat
