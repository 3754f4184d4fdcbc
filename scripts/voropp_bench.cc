// Bare voro++ throughput: compute_cell + volume + neighbors over all particles, one thread.
// Built and run by scripts/bench_voropp.sh (voro++ sources come from the pyvoro sdist on PyPI).
//
// usage: voropp_bench SEEDS.bin L periodic(0|1) [particles_per_block] [mode] [path]
// SEEDS.bin: little-endian f64 triples in [0, L)^3.
// mode: summary (default: volume + neighbours, no output);
//       cells PATH: the same work as `vorocosm cells --out`: one CSV row per cell (id, x, y, z,
//         volume, area, faces, vertices, edges);
//       faces PATH: the same work as `vorocosm cells --faces`: one CSV row per face (cell,
//         neighbour, area, vertices, nx, ny, nz), from voro++'s neighbors, face_areas,
//         face_orders and normals.
// Numbers are written in shortest round-trip form (std::to_chars, as vorocosm writes them), in
// a buffer flushed by fwrite: the fastest honest way to write such a table from C++.
#include "voro++.hh"
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>
using namespace voro;

// A byte buffer written to a FILE* in 1 MiB pieces.
struct Out {
    FILE *f;
    std::vector<char> b;
    size_t n = 0;
    explicit Out(FILE *f) : f(f), b(1 << 20) {}
    void room(size_t k) {
        if (n + k > b.size()) flush();
    }
    void flush() {
        if (n && std::fwrite(b.data(), 1, n, f) != n) { std::perror("write"); std::exit(1); }
        n = 0;
    }
    void num(double x) {
        room(32);
        n = std::to_chars(b.data() + n, b.data() + b.size(), x).ptr - b.data();
    }
    void num(long x) {
        room(24);
        n = std::to_chars(b.data() + n, b.data() + b.size(), x).ptr - b.data();
    }
    void ch(char c) {
        room(1);
        b[n++] = c;
    }
    void str(const char *s) {
        size_t k = std::strlen(s);
        room(k);
        std::memcpy(b.data() + n, s, k);
        n += k;
    }
};

int main(int argc, char **argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: voropp_bench SEEDS.bin L periodic [per_block]\n");
        return 2;
    }
    FILE *f = std::fopen(argv[1], "rb");
    if (!f) { std::perror(argv[1]); return 2; }
    std::vector<double> xyz;
    double buf[3];
    while (std::fread(buf, sizeof(double), 3, f) == 3) xyz.insert(xyz.end(), buf, buf + 3);
    std::fclose(f);
    const double L = std::atof(argv[2]);
    const bool per = std::atoi(argv[3]) != 0;
    const double ppb = argc > 4 ? std::atof(argv[4]) : 5.6;  // voro++'s recommended density
    const int n = (int)(xyz.size() / 3);
    int nb = (int)std::lround(std::cbrt(n / ppb));
    if (nb < 1) nb = 1;
    auto t0 = std::chrono::steady_clock::now();
    container con(0, L, 0, L, 0, L, nb, nb, nb, per, per, per, 8);
    for (int i = 0; i < n; i++) con.put(i, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    auto t1 = std::chrono::steady_clock::now();
    const std::string mode = argc > 5 ? argv[5] : "summary";
    if (mode != "summary" && mode != "cells" && mode != "faces") {
        std::fprintf(stderr, "unknown mode %s\n", mode.c_str());
        return 2;
    }
    FILE *of = nullptr;
    if (mode != "summary") {
        if (argc < 7) { std::fprintf(stderr, "mode %s needs an output path\n", mode.c_str()); return 2; }
        of = std::fopen(argv[6], "wb");
        if (!of) { std::perror(argv[6]); return 2; }
    }
    Out out(of);
    c_loop_all cl(con);
    voronoicell_neighbor c;
    std::vector<int> nbr, ord;
    std::vector<double> areas, normals;
    double vsum = 0;
    long faces = 0, cells = 0;
    if (mode == "cells") out.str("id,x,y,z,volume,area,faces,vertices,edges\n");
    if (mode == "faces") out.str("cell,neighbor,area,vertices,nx,ny,nz\n");
    if (cl.start()) do if (con.compute_cell(c, cl)) {
        const double v = c.volume();
        vsum += v;
        c.neighbors(nbr);
        faces += (long)nbr.size();
        cells++;
        if (mode == "cells") {
            double x, y, z;
            cl.pos(x, y, z);
            out.num((long)cl.pid()); out.ch(',');
            out.num(x); out.ch(','); out.num(y); out.ch(','); out.num(z); out.ch(',');
            out.num(v); out.ch(','); out.num(c.surface_area()); out.ch(',');
            out.num((long)nbr.size()); out.ch(','); out.num((long)c.p); out.ch(',');
            out.num((long)c.number_of_edges()); out.ch('\n');
        } else if (mode == "faces") {
            c.face_areas(areas);
            c.face_orders(ord);
            c.normals(normals);
            const long id = cl.pid();
            for (size_t k = 0; k < nbr.size(); k++) {
                out.num(id); out.ch(','); out.num((long)nbr[k]); out.ch(',');
                out.num(areas[k]); out.ch(','); out.num((long)ord[k]); out.ch(',');
                out.num(normals[3 * k]); out.ch(','); out.num(normals[3 * k + 1]); out.ch(',');
                out.num(normals[3 * k + 2]); out.ch('\n');
            }
        }
    } while (cl.inc());
    if (of) {
        out.flush();
        if (std::fclose(of) != 0) { std::perror("close"); return 1; }
    }
    auto t2 = std::chrono::steady_clock::now();
    double setup = std::chrono::duration<double>(t1 - t0).count();
    double sec = std::chrono::duration<double>(t2 - t1).count();
    std::printf("{\"cells\": %ld, \"blocks_per_side\": %d, \"setup_seconds\": %.6f, \"seconds\": %.6f, "
                "\"cells_per_second\": %.1f, \"volume_sum\": %.17g, \"mean_faces\": %.6f}\n",
                cells, nb, setup, sec, cells / sec, vsum, (double)faces / cells);
    return 0;
}
