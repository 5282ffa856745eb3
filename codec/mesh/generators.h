// Simple closed and open test meshes with exact, known topology. All are consistently
// oriented with outward (or +z for the grid) normals, manifold, one component, and
// deterministic (same output on every platform).
#pragma once
#include "common/mesh.h"

namespace nmsh {

// Icosahedron with each triangle split 4:1 `subdivisions` times, vertices projected to the
// sphere of `radius` about the origin. V = 10*4^s + 2, F = 20*4^s, genus 0, closed.
Mesh icosphere(int subdivisions, double radius = 1.0);

// Torus about the z axis: tube centre circle radius R, tube radius r, `nu` segments around
// z and `nv` around the tube (each >= 3). V = nu*nv, F = 2*nu*nv, genus 1, closed.
Mesh torus(double R, double r, int nu, int nv);

// Latitude-longitude sphere of `radius`: `segments` around z (>= 3) and `rings` bands from
// pole to pole (>= 2), the poles fans of `segments` triangles (the valence of a CAD or
// modelling-tool export's poles). V = segments*(rings-1) + 2, F = 2*segments*(rings-1),
// genus 0, closed.
Mesh uv_sphere(int segments, int rings, double radius = 1.0);

// Planar grid of nx by ny cells (each >= 1) covering [0,width] x [0,height] at z = 0,
// normals +z. V = (nx+1)(ny+1), F = 2*nx*ny, one boundary loop, a disk.
Mesh grid(int nx, int ny, double width = 1.0, double height = 1.0);

// Axis-aligned cube of edge `side` centred at the origin, each face an n by n grid
// (n >= 1): flat faces, sharp edges. V = 6n^2 + 2, F = 12n^2, genus 0, closed.
Mesh cube(double side = 1.0, int n = 1);

// Appends to `m` a closed cone over a hexagon: apex at `apex`, base at apex + (0, 0, dir)
// (dir = +1 or -1), outward. 8 vertices (apex, base centre, 6 rim), 12 faces. Two of them
// apex to apex make a bowtie once the apexes are one vertex.
void add_closed_cone(Mesh& m, Vec3 apex, double dir);

}  // namespace nmsh
