! DSM_NUM_THREADS for an unchanged legacy program: run.sh runs this program with
! DSM_NUM_THREADS=1 and =2 (and =0, all cores). It builds a lattice large enough
! for threaded assembly (> 20 000 elements), checks that dsm_ext's dsm_threads()
! reports the count given as its second argument, and writes init's arrays and
! compev's result in the legacy output format to the file named by its first
! argument; capi/tests/ffi_link.rs compares each run with the Rust API (one thread)
! and the threaded run with the one-thread run (1e-12 relative).
program threads
  use dsm
  use dsm_ext, only: dsm_threads
  implicit none
  integer, parameter :: dp = kind(1d0), out = 20, nx = 90, ny = 80
  integer, allocatable :: blist(:,:), dlist(:,:)
  real(dp), allocatable :: x(:), v(:)
  real(dp) :: e
  integer :: nnode, nb, nd, i, j, want
  character(len=512) :: outfile, arg

  call get_command_argument(1, outfile)
  call get_command_argument(2, arg)
  read(arg, *) want
  nnode = (nx + 1) * (ny + 1)
  allocate(blist(3*nx*ny + nx + ny, 3), dlist(3*nx*ny, 5), x(3*nnode), v(3*nnode))
  nb = 0
  nd = 0
  do j = 0, ny
    do i = 0, nx
      if (i < nx) call add_bond(id(i, j), id(i+1, j), 1)
      if (j < ny) call add_bond(id(i, j), id(i, j+1), 1)
      if (i > 0 .and. j < ny) call add_bond(id(i, j), id(i-1, j+1), 2)
      x(3*id(i, j) - 2) = i + 0.5_dp * j + 0.01_dp * cos(0.3_dp * i * j)
      x(3*id(i, j) - 1) = j * sqrt(3.0_dp) / 2
      x(3*id(i, j)) = 0.1_dp * sin(0.2_dp * i) * cos(0.15_dp * j)
    end do
  end do
  do j = 0, ny - 1
    do i = 0, nx - 1
      call add_hinge(id(i, j), id(i+1, j), id(i, j+1), id(i+1, j+1))
    end do
  end do
  call init(blist(1:nb, :), dlist(1:nd, :), [1.0_dp, 1.3_dp], [1.0_dp, 1.0_dp], [0.2_dp], &
            [0.0_dp], nnode)
  if (want > 0 .and. dsm_threads() /= want) then
    write(*, '(a,i0,a,i0)') 'FAIL: dsm_threads() = ', dsm_threads(), ', expected ', want
    stop 1
  end if
  if (dsm_threads() < 1) stop 1
  call compev(x, e, v)
  open(out, file=trim(outfile), status='replace', action='write')
  write(out, '(a)') 'mesh'
  write(out, '(a,1x,i0)') 'nnode', nnode
  write(out, '(a,2(1x,i0))') 'blist', nb, 3
  write(out, '(i0)') blist(1:nb, :)
  write(out, '(a,2(1x,i0))') 'dlist', nd, 5
  write(out, '(i0)') dlist(1:nd, :)
  write(out, '(a/es24.16/es24.16)') 'S 2', 1.0_dp, 1.3_dp
  write(out, '(a/es24.16/es24.16)') 'r0_ 2', 1.0_dp, 1.0_dp
  write(out, '(a/es24.16)') 'B 1', 0.2_dp
  write(out, '(a/es24.16)') 'phi0_ 1', 0.0_dp
  write(out, '(a)') 'point perturbed'
  write(out, '(a,1x,i0)') 'x', size(x)
  write(out, '(es24.16)') x
  write(out, '(a/es24.16)') 'e 1', e
  write(out, '(a,1x,i0)') 'v', size(v)
  write(out, '(es24.16)') v
  close(out)
  write(*, '(a,i0,a,i0,a,i0,a,es23.15)') 'threads: ', nb + nd, ' elements, ', dsm_threads(), &
    ' thread(s) (asked ', want, '), e = ', e

contains

  integer function id(i, j)
    integer, intent(in) :: i, j
    id = j * (nx + 1) + i + 1
  end function id

  subroutine add_bond(p, q, t)
    integer, intent(in) :: p, q, t
    nb = nb + 1
    blist(nb, :) = [p, q, t]
  end subroutine add_bond

  subroutine add_hinge(w1, p, q, w2)
    integer, intent(in) :: w1, p, q, w2
    nd = nd + 1
    dlist(nd, :) = [w1, p, q, w2, 1]
  end subroutine add_hinge

end program threads
