! A program written like a legacy pathfinding code against the thesis's module:
! the four legacy calls from `use dsm`, its own small L-BFGS loop, rank-2 coordinates x(3,nnode)
! passed by sequence association, array sections (non-contiguous ones too)
! passed to init, and a second init with a different mesh.
!
! Self-checks (exit 1 on failure): convergence, comph vs comphdiff, symmetry,
! the six zero eigenvalues of comph at a free flat rest state (LAPACK dsyev),
! and the extended entry points of `use dsm_ext` against the legacy ones.
! It also writes every input and result (es24.16) to the file named by its first
! argument; capi/tests/ffi_link.rs rebuilds the same models with the Rust API and
! compares (the reference values are Rust's, never this program's own).
program legacy_path
  use dsm
  use dsm_ext, only: compe, hessvec, count_degenerate, comph_sparse_nnz, comph_sparse, &
    dsm_finalize, dsm_ndof
  implicit none
  integer, parameter :: dp = kind(1d0), out = 20
  integer :: nfail = 0
  character(len=512) :: outfile

  call get_command_argument(1, outfile)
  if (len_trim(outfile) == 0) outfile = 'legacy_out.txt'
  open(out, file=trim(outfile), status='replace', action='write')

  call run_mesh(4, 3, .true.)   ! mesh 1: 20 nodes, flat rest state checks, full Hessian output
  call run_mesh(3, 2, .false.)  ! mesh 2: re-init with 12 nodes, curved rest state

  close(out)
  call dsm_finalize()
  if (nfail > 0) then
    write(*, '(a,i0,a)') 'legacy_path: ', nfail, ' check(s) failed'
    stop 1
  end if
  write(*, '(a)') 'legacy_path: all checks passed'

contains

  subroutine check(ok, what)
    logical, intent(in) :: ok
    character(len=*), intent(in) :: what
    if (.not. ok) then
      nfail = nfail + 1
      write(*, '(a,a)') 'FAIL: ', what
    end if
  end subroutine check

  ! Triangular lattice of equilateral triangles (edge 1) on (nx+1) x (ny+1) nodes.
  ! Bonds: type 1 horizontal, 2 diagonal, 3 anti-diagonal. Hinges: type 1 on
  ! horizontal edges, type 2 on the others. Lists are written into bigger arrays
  ! (bigb rows 1,3,5,..., columns 2..4; bigd rows 1..nd, columns 3..7) so that the
  ! sections passed to init are non-contiguous, as a legacy code's work arrays may be.
  subroutine lattice(nx, ny, pts, bigb, nb, bigd, nd)
    integer, intent(in) :: nx, ny
    real(dp), allocatable, intent(out) :: pts(:,:)
    integer, allocatable, intent(out) :: bigb(:,:), bigd(:,:)
    integer, intent(out) :: nb, nd
    integer :: i, j
    allocate(pts(3, (nx+1)*(ny+1)))
    allocate(bigb(2*(3*nx*ny + nx + ny), 5), bigd(3*nx*ny + 10, 8))
    bigb = -1
    bigd = -1
    do j = 0, ny
      do i = 0, nx
        pts(:, id(i, j, nx)) = [i + 0.5_dp*j, j*sqrt(3.0_dp)/2, 0.0_dp]
      end do
    end do
    nb = 0
    nd = 0
    do j = 0, ny
      do i = 0, nx
        if (i < nx) call add(bigb, nb, 2, 2, [id(i, j, nx), id(i+1, j, nx), 1])
        if (j < ny) call add(bigb, nb, 2, 2, [id(i, j, nx), id(i, j+1, nx), 2])
        if (i < nx .and. j < ny) call add(bigb, nb, 2, 2, [id(i+1, j, nx), id(i, j+1, nx), 3])
        if (i < nx .and. j > 0 .and. j < ny) &
          call add(bigd, nd, 1, 3, [id(i, j+1, nx), id(i, j, nx), id(i+1, j, nx), id(i+1, j-1, nx), 1])
        if (j < ny .and. i >= 1 .and. i <= nx-1) &
          call add(bigd, nd, 1, 3, [id(i+1, j, nx), id(i, j, nx), id(i, j+1, nx), id(i-1, j+1, nx), 2])
        if (i < nx .and. j < ny) &
          call add(bigd, nd, 1, 3, [id(i, j, nx), id(i+1, j, nx), id(i, j+1, nx), id(i+1, j+1, nx), 2])
      end do
    end do
  end subroutine lattice

  ! Appends one row to a list kept in a bigger work array, at row stride*(n-1)+1
  ! starting in column col0 (bonds: stride 2, columns 2..4; hinges: stride 1, columns 3..7).
  subroutine add(big, n, stride, col0, row)
    integer, intent(inout) :: big(:,:), n
    integer, intent(in) :: stride, col0, row(:)
    n = n + 1
    big(stride*(n-1) + 1, col0:col0 + size(row) - 1) = row
  end subroutine add

  integer function id(i, j, nx)
    integer, intent(in) :: i, j, nx
    id = j*(nx+1) + i + 1
  end function id

  subroutine run_mesh(nx, ny, flat_checks)
    integer, intent(in) :: nx, ny
    logical, intent(in) :: flat_checks
    real(dp), allocatable :: pts(:,:), x(:,:), g(:,:), h(:,:), hd(:,:), w(:), work(:)
    real(dp), allocatable :: xw(:), p(:), hp(:), val(:), hs(:,:)
    integer(8), allocatable :: colptr(:), rowidx(:)
    integer, allocatable :: bigb(:,:), bigd(:,:)
    real(dp) :: bpar(2, 3), dpar(2, 2), e, e2, hmax, lmax
    integer :: nb, nd, nn, ndof, i, j, k, info, nzero, npos, iters
    integer(8) :: nnz

    call lattice(nx, ny, pts, bigb, nb, bigd, nd)
    nn = size(pts, 2)
    ndof = 3*nn
    ! Per-type parameters in rows of a 2-D array: passing a row is a strided section.
    bpar(1, :) = [2.0_dp, 3.0_dp, 2.5_dp]   ! S
    bpar(2, :) = [1.0_dp, 1.0_dp, 1.0_dp]   ! r0_ : the lattice is at rest
    dpar(:, 1) = [0.4_dp, 0.6_dp]           ! B
    dpar(:, 2) = [0.0_dp, 0.0_dp]           ! phi0_: flat rest hinges
    if (.not. flat_checks) then
      bpar(2, :) = [1.0_dp, 1.1_dp, 0.95_dp]
      dpar(:, 2) = [0.2_dp, -0.1_dp]
    end if

    call init(bigb(1:2*nb-1:2, 2:4), bigd(1:nd, 3:7), bpar(1, :), bpar(2, :), &
              dpar(:, 1), dpar(:, 2), nn)
    call check(dsm_ndof() == ndof, 'ndof after init')

    write(out, '(a)') 'mesh'
    write(out, '(a,1x,i0)') 'nnode', nn
    write(out, '(a,2(1x,i0))') 'blist', nb, 3
    write(out, '(i0)') ((bigb(2*i-1, 1+j), i = 1, nb), j = 1, 3)
    write(out, '(a,2(1x,i0))') 'dlist', nd, 5
    write(out, '(i0)') ((bigd(i, 2+j), i = 1, nd), j = 1, 5)
    call put('S', bpar(1, :))
    call put('r0_', bpar(2, :))
    call put('B', dpar(:, 1))
    call put('phi0_', dpar(:, 2))

    allocate(x(3, nn), g(3, nn), h(ndof, ndof), hd(ndof, ndof))
    if (flat_checks) then
      ! Free flat rest state: zero energy and gradient, exactly six zero eigenvalues.
      x = pts
      call compev(x, e, g)
      call check(abs(e) < 1e-14_dp .and. maxval(abs(g)) < 1e-13_dp, 'rest state has e = 0, v = 0')
      call comph(x, h)
      allocate(w(ndof), work(3*ndof))
      hd = h
      call dsyev('N', 'U', ndof, hd, ndof, w, work, size(work), info)
      call check(info == 0, 'dsyev info')
      lmax = maxval(abs(w))
      nzero = count(abs(w) < 1e-10_dp*lmax)
      npos = count(w > 1e-6_dp*lmax)
      write(*, '(a,i0,a,i0,a,es10.3,a,es10.3)') 'flat rest state: ', nzero, ' zero and ', npos, &
        ' positive eigenvalues; 7th smallest / largest = ', w(7)/lmax, ', largest = ', lmax
      call check(nzero == 6 .and. npos == ndof - 6, 'six zero eigenvalues, the rest positive')
      deallocate(w, work)
    end if

    ! Perturb and minimise with L-BFGS: the legacy way, x(3,nnode) into x(ndof).
    do k = 1, nn
      x(:, k) = pts(:, k) + 0.05_dp*[sin(1.3_dp*k), cos(0.7_dp*k), sin(2.1_dp*k + 0.4_dp)]
    end do
    call point('perturbed', x, with_h=.true.)
    call lbfgs(x, nn, iters)
    call compev(x, e, g)
    write(*, '(a,i0,a,i0,a,es10.3,a,es23.15)') 'mesh ', nn, ' nodes: L-BFGS ', iters, &
      ' iterations, max|v| = ', maxval(abs(g)), ', e = ', e
    call check(maxval(abs(g)) < 1e-7_dp, 'L-BFGS converged')
    call point('minimum', x, with_h=flat_checks)

    ! comph (exact) against comphdiff (central differences), and symmetry.
    call comph(x, h)
    call comphdiff(x, hd)
    hmax = maxval(abs(h))
    write(*, '(a,es10.3,a,es10.3)') '  max|comph - comphdiff| = ', maxval(abs(h - hd)), &
      ', max|h| = ', hmax
    call check(maxval(abs(h - hd)) < 1e-6_dp*hmax, 'comph vs comphdiff')
    call check(maxval(abs(h - transpose(h))) <= 1e-14_dp*hmax, 'comph symmetric')

    ! Extended entry points against the legacy ones; x passed as the head of a
    ! longer work array.
    allocate(xw(ndof + 50), p(ndof), hp(ndof))
    xw = 99.0_dp
    xw(1:ndof) = reshape(x, [ndof])
    call compe(xw, e2)
    call check(abs(e2 - e) <= 1e-14_dp*abs(e), 'compe vs compev')
    do i = 1, ndof
      p(i) = cos(0.37_dp*i)
    end do
    call hessvec(xw, p, hp)
    call check(maxval(abs(hp - matmul(h, p))) <= 1e-12_dp*hmax*ndof, 'hessvec vs comph')
    call check(count_degenerate(xw) == 0, 'no degenerate elements')
    nnz = comph_sparse_nnz()
    allocate(colptr(ndof+1), rowidx(nnz), val(nnz), hs(ndof, ndof))
    call comph_sparse(xw, colptr, rowidx, val)
    hs = 0
    do j = 1, ndof
      do k = int(colptr(j)), int(colptr(j+1)) - 1
        hs(rowidx(k), j) = val(k)
      end do
    end do
    call check(colptr(1) == 1 .and. colptr(ndof+1) == nnz + 1, 'comph_sparse is 1-based')
    call check(maxval(abs(hs - h)) <= 1e-14_dp*hmax, 'comph_sparse vs comph')
  end subroutine run_mesh

  subroutine put(name, a)
    character(len=*), intent(in) :: name
    real(dp), intent(in) :: a(:)
    write(out, '(a,1x,i0)') name, size(a)
    write(out, '(es24.16)') a
  end subroutine put

  ! Writes x, e, v (and h) at x; the Rust side recomputes them.
  subroutine point(label, x, with_h)
    character(len=*), intent(in) :: label
    real(dp), intent(in) :: x(:,:)
    logical, intent(in) :: with_h
    real(dp) :: e, v(size(x)), hh(size(x), size(x))
    call compev(x, e, v)
    write(out, '(a,1x,a)') 'point', label
    write(out, '(a,1x,i0)') 'x', size(x)
    write(out, '(es24.16)') x
    write(out, '(a,1x,i0)') 'e', 1
    write(out, '(es24.16)') e
    write(out, '(a,1x,i0)') 'v', size(v)
    write(out, '(es24.16)') v
    if (with_h) then
      call comph(x, hh)
      write(out, '(a,1x,i0)') 'h', size(hh)
      write(out, '(es24.16)') hh
    end if
  end subroutine point

  ! Limited-memory BFGS (two-loop recursion, m = 8) with Armijo backtracking.
  subroutine lbfgs(x, nn, iters)
    integer, intent(in) :: nn
    real(dp), intent(inout) :: x(3, nn)
    integer, intent(out) :: iters
    integer, parameter :: m = 8, maxit = 5000
    ! The legacy energy kb (1 + cos(phi - phi0)) is resolved only to ~1e-16 absolute
    ! near a minimum, so an energy-based line search cannot go much below |v| ~ 1e-8.
    real(dp), parameter :: gtol = 1e-7_dp
    real(dp) :: s(3*nn, m), y(3*nn, m), rho(m), alpha(m)
    real(dp) :: g(3, nn), gnew(3, nn), xnew(3, nn), d(3*nn), q(3*nn)
    real(dp) :: e, enew, step, beta, gamma, sy
    integer :: k, i, j, nstored, newest
    call compev(x, e, g)
    nstored = 0
    newest = 0
    do k = 1, maxit
      iters = k - 1
      if (maxval(abs(g)) < gtol) return
      q = reshape(g, [3*nn])
      do i = 0, nstored - 1
        j = modulo(newest - 1 - i, m) + 1
        alpha(j) = rho(j)*dot_product(s(:, j), q)
        q = q - alpha(j)*y(:, j)
      end do
      gamma = 1.0_dp
      if (nstored > 0) gamma = dot_product(s(:, newest), y(:, newest)) / &
                               dot_product(y(:, newest), y(:, newest))
      d = gamma*q
      do i = nstored - 1, 0, -1
        j = modulo(newest - 1 - i, m) + 1
        beta = rho(j)*dot_product(y(:, j), d)
        d = d + s(:, j)*(alpha(j) - beta)
      end do
      d = -d
      if (dot_product(d, reshape(g, [3*nn])) >= 0) then
        d = -reshape(g, [3*nn])
        nstored = 0
      end if
      step = 1.0_dp
      do
        xnew = x + step*reshape(d, [3, nn])
        call compev(xnew, enew, gnew)
        if (enew <= e + 1e-4_dp*step*dot_product(d, reshape(g, [3*nn]))) exit
        step = 0.5_dp*step
        if (step < 1e-12_dp) return  ! line search stalled
      end do
      sy = dot_product(reshape(xnew - x, [3*nn]), reshape(gnew - g, [3*nn]))
      if (sy > 1e-16_dp) then
        newest = modulo(newest, m) + 1
        s(:, newest) = reshape(xnew - x, [3*nn])
        y(:, newest) = reshape(gnew - g, [3*nn])
        rho(newest) = 1.0_dp/sy
        nstored = min(nstored + 1, m)
      end if
      x = xnew
      g = gnew
      e = enew
    end do
    iters = maxit
  end subroutine lbfgs

end program legacy_path
