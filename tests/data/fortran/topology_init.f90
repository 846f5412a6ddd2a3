! From a triangle mesh to init/compev in a legacy Fortran program, two ways:
!  A. build_topology on a mesh made here (module dsm_ext);
!  B. init on the arrays of a model file written by `dsm topology mesh.inp`.
! usage: topology_init MODEL_TXT OUT_TXT     (driven by tests/topology_fortran.rs)
program topology_init
  use dsm
  use dsm_ext, only: build_topology
  implicit none
  integer, parameter :: nx = 4, ny = 3
  double precision, parameter :: a = 1d0, E = 70d0, nu = 0.3d0, t = 0.1d0
  integer, allocatable :: tri(:,:), blist(:,:), dlist(:,:)
  double precision, allocatable :: x(:,:), xp(:,:), v(:), S(:), r0_(:), B(:), phi0_(:)
  double precision :: en
  character(len=512) :: model_path, out_path
  character(len=200) :: msg
  integer :: i, j, k, nnode, ntri, id00, id10, id01, id11, u, st

  call get_command_argument(1, model_path)
  call get_command_argument(2, out_path)
  open(newunit=u, file=trim(out_path), status='replace', action='write')

  ! --- A: an equilateral sheet bent to z = 0.1 x**2 (node layout of dsm::mesh::rectangle_equilateral)
  nnode = (nx + 1) * (ny + 1)
  ntri = 2 * nx * ny
  allocate(x(3, nnode), tri(ntri, 3))
  do j = 0, ny
    do i = 0, nx
      k = j * (nx + 1) + i + 1
      x(1, k) = a * i
      if (mod(j, 2) == 1) x(1, k) = x(1, k) + 0.5d0 * a
      x(2, k) = a * sqrt(3d0) / 2d0 * j
      x(3, k) = 0.1d0 * x(1, k)**2
    end do
  end do
  k = 0
  do j = 0, ny - 1
    do i = 0, nx - 1
      id00 = j * (nx + 1) + i + 1
      id10 = id00 + 1
      id01 = id00 + nx + 1
      id11 = id01 + 1
      if (mod(j, 2) == 0) then
        tri(k + 1, :) = [id00, id10, id01]
        tri(k + 2, :) = [id10, id11, id01]
      else
        tri(k + 1, :) = [id00, id10, id11]
        tri(k + 2, :) = [id00, id11, id01]
      end if
      k = k + 2
    end do
  end do
  call build_topology(tri, x, E, nu, t, blist, dlist, S, r0_, B, phi0_)
  call init(blist, dlist, S, r0_, B, phi0_, nnode)
  allocate(v(3 * nnode))
  call compev(x, en, v)
  write(u, '(a,3(1x,i0))') 'A_sizes', size(blist, 1), size(dlist, 1), size(S)
  write(u, '(a,2(1x,es24.16e3))') 'A_rest', en, maxval(abs(v))
  xp = x
  call perturb(xp)
  call compev(xp, en, v)
  write(u, '(a,1x,es24.16e3)') 'A_pert', en
  write(u, '(3(es24.16e3,1x))') v
  ! bad mesh with stat=: a duplicated triangle is named, outputs unallocated
  tri(2, :) = tri(1, [2, 3, 1])
  call build_topology(tri, x, E, nu, t, blist, dlist, S, r0_, B, phi0_, stat=st, errmsg=msg)
  write(u, '(a,1x,i0,1x,l1,1x,a)') 'A_bad', st, allocated(blist), trim(msg)
  deallocate(x, v)

  ! --- B: the init arrays of a model file (format: dsm::io::legacy_text)
  call read_model(trim(model_path))
  call init(blist, dlist, S, r0_, B, phi0_, nnode)
  allocate(v(3 * nnode))
  call compev(x, en, v)
  write(u, '(a,2(1x,es24.16e3))') 'B_rest', en, maxval(abs(v))
  xp = x
  call perturb(xp)
  call compev(xp, en, v)
  write(u, '(a,1x,es24.16e3)') 'B_pert', en
  write(u, '(3(es24.16e3,1x))') v
  close(u)

contains

  !> x(d,i) += 0.01 sin(1.3 k), k = 3 (i-1) + (d-1): the same displacement as the Rust test.
  subroutine perturb(y)
    double precision, intent(inout) :: y(:,:)
    integer :: d, n
    do n = 1, size(y, 2)
      do d = 1, 3
        y(d, n) = y(d, n) + 0.01d0 * sin(1.3d0 * (3 * (n - 1) + d - 1))
      end do
    end do
  end subroutine perturb

  !> Reads the sections nnode, coordinates, bond_types, dihedral_types, bonds,
  !> dihedrals in the order `dsm topology` writes them (after two comment lines).
  subroutine read_model(path)
    character(len=*), intent(in) :: path
    character(len=64) :: word
    integer :: m, n, r
    open(newunit=m, file=path, status='old', action='read')
    read(m, '(a)') word
    read(m, '(a)') word
    read(m, *) word, nnode
    read(m, *) word
    if (allocated(x)) deallocate(x)
    if (allocated(S)) deallocate(S, r0_)
    if (allocated(B)) deallocate(B, phi0_)
    if (allocated(blist)) deallocate(blist)
    if (allocated(dlist)) deallocate(dlist)
    allocate(x(3, nnode))
    do r = 1, nnode
      read(m, *) x(:, r)
    end do
    read(m, *) word, n
    allocate(S(n), r0_(n))
    do r = 1, n
      read(m, *) S(r), r0_(r)
    end do
    read(m, *) word, n
    allocate(B(n), phi0_(n))
    do r = 1, n
      read(m, *) B(r), phi0_(r)
    end do
    read(m, *) word, n
    allocate(blist(n, 3))
    do r = 1, n
      read(m, *) blist(r, :)
    end do
    read(m, *) word, n
    allocate(dlist(n, 5))
    do r = 1, n
      read(m, *) dlist(r, :)
    end do
    close(m)
  end subroutine read_model

end program topology_init
