! Benchmark driver for the thesis-style baseline (benches only).
! Usage: driver FILE MODE REPS
!   FILE: binary stream written by benches/dsm_bench.rs (little-endian):
!         int32 nnode, nbond, ndih, nbtype, ndtype; real64 x(3*nnode);
!         int32 blist(nbond,3), dlist(ndih,5) (column-major, 1-based);
!         real64 S(nbtype), r0(nbtype), B(ndtype), phi0(ndtype)
!   MODE: ev (compev), h (comph, dense hyper-dual), hdiff (comphdiff)
! Prints one line: "MODE seconds=<min over REPS> check=<e or sum(h**2)> check2=<sum(v**2)>".
program driver
  use thesis_dsm
  implicit none
  character(len=512) :: file, mode, arg
  integer :: reps, nnode, nbond, ndih, nbtype, ndtype, u, k
  integer, allocatable :: blist(:,:), dlist(:,:)
  double precision, allocatable :: x(:), v(:), h(:,:), s(:), r0(:), b(:), phi0(:)
  double precision :: e, best, t
  integer(8) :: c0, c1, rate
  call get_command_argument(1, file)
  call get_command_argument(2, mode)
  call get_command_argument(3, arg)
  read(arg, *) reps
  open(newunit=u, file=trim(file), access='stream', form='unformatted', status='old')
  read(u) nnode, nbond, ndih, nbtype, ndtype
  allocate(x(3*nnode), v(3*nnode), blist(nbond,3), dlist(ndih,5))
  allocate(s(nbtype), r0(nbtype), b(ndtype), phi0(ndtype))
  read(u) x, blist, dlist, s, r0, b, phi0
  close(u)
  call init(blist, dlist, s, r0, b, phi0, nnode)
  best = huge(1d0)
  if (trim(mode) == 'ev') then
    do k = 1, reps
      call system_clock(c0, rate)
      call compev(x, e, v)
      call system_clock(c1)
      t = dble(c1 - c0)/dble(rate)
      best = min(best, t)
    enddo
    write(*, '(a,es23.16,a,es23.16,a,es23.16)') 'ev seconds=', best, ' check=', e, ' check2=', sum(v**2)
  else
    allocate(h(3*nnode, 3*nnode))
    do k = 1, reps
      call system_clock(c0, rate)
      if (trim(mode) == 'h') then
        call comph(x, h)
      else
        call comphdiff(x, h)
      endif
      call system_clock(c1)
      t = dble(c1 - c0)/dble(rate)
      best = min(best, t)
    enddo
    write(*, '(a,a,es23.16,a,es23.16,a,es23.16)') trim(mode), ' seconds=', best, ' check=', sum(h**2), &
         ' check2=', 0d0
  endif
end program driver
