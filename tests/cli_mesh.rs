//! The `vorocosm mesh` command line: exact interface, files read back, clear errors (exit 2).

mod cli_common;
use cli_common::{fails, run_json, tmp};

mod mesh_readers;
use mesh_readers::{read_obj, read_ply, read_vtk, read_vtu};

#[test]
fn every_format_from_the_command_line() {
    let vtk = tmp("a.vtk");
    let j = run_json(&[
        "mesh",
        "--lattice",
        "sc",
        "--per-side",
        "3",
        "--format",
        "vtk",
        "--out",
        vtk.to_str().unwrap(),
        "--summary",
    ]);
    assert_eq!(j["cells"], 27);
    assert_eq!(j["points"], 64);
    let r = read_vtk(&std::fs::read_to_string(&vtk).unwrap());
    assert_eq!(r.cells.len(), 27);
    assert_eq!(r.points.len(), 64);
    assert!(r.data["volume"]
        .iter()
        .all(|&v| (v - 1.0 / 27.0).abs() < 1e-15));

    let vtu = tmp("a.vtu");
    run_json(&[
        "mesh",
        "--poisson",
        "100",
        "--seed",
        "5",
        "--box",
        "0,0,0,2,1,1",
        "--format",
        "vtu",
        "--faces-only",
        "--out",
        vtu.to_str().unwrap(),
        "--summary",
    ]);
    let r = read_vtu(&mesh_readers::vtk_xml_to_ascii(
        &std::fs::read(&vtu).unwrap(),
    ));
    assert!(r.cells.is_empty() && !r.faces.is_empty());
    assert!(r.points.iter().all(|p| p[0] <= 2.0 && p[1] <= 1.0));

    let ply = tmp("a.ply");
    let j = run_json(&[
        "mesh",
        "--poisson",
        "200",
        "--periodic",
        "--format",
        "ply",
        "--faces-only",
        "--select",
        "sphere:0.5,0.5,0.5,0.3",
        "--out",
        ply.to_str().unwrap(),
        "--summary",
    ]);
    let r = read_ply(&std::fs::read(&ply).unwrap());
    assert_eq!(r.faces.len() as u64, j["faces"].as_u64().unwrap());
    assert_eq!(r.points.len() as u64, j["points"].as_u64().unwrap());
    assert_eq!(j["periodic"], true);

    let plya = tmp("b.ply");
    run_json(&[
        "mesh",
        "--poisson",
        "200",
        "--periodic",
        "--format",
        "ply",
        "--faces-only",
        "--ascii",
        "--select",
        "sphere:0.5,0.5,0.5,0.3",
        "--out",
        plya.to_str().unwrap(),
        "--summary",
    ]);
    assert!(std::fs::read_to_string(&plya)
        .unwrap()
        .contains("format ascii 1.0"));
    assert_eq!(read_ply(&std::fs::read(&plya).unwrap()), r);

    let ids = tmp("ids.txt");
    std::fs::write(&ids, "0 1 2\n5\n").unwrap();
    let obj = tmp("a.obj");
    let j = run_json(&[
        "mesh",
        "--poisson",
        "50",
        "--format",
        "obj",
        "--select",
        &format!("ids:{}", ids.display()),
        "--out",
        obj.to_str().unwrap(),
        "--summary",
    ]);
    assert_eq!(j["cells"], 4);
    let r = read_obj(&std::fs::read_to_string(&obj).unwrap());
    let names: Vec<&str> = r.groups.iter().map(|g| g.0.as_str()).collect();
    assert_eq!(names, ["cell_0", "cell_1", "cell_2", "cell_5"]);

    let plane = tmp("p.vtk");
    let j = run_json(&[
        "mesh",
        "--lattice",
        "sc",
        "--per-side",
        "4",
        "--format",
        "vtk",
        "--select",
        "plane:1,0,0,1/2",
        "--out",
        plane.to_str().unwrap(),
        "--summary",
    ]);
    assert_eq!(j["cells"], 16);
    std::fs::remove_dir_all(vtk.parent().unwrap()).unwrap();
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    let out = tmp("x.vtk");
    let o = out.to_str().unwrap();
    fails(
        &["mesh", "--poisson", "10", "--format", "stl", "--out", o],
        "stl",
    );
    fails(&["mesh", "--poisson", "10", "--format", "vtk"], "--out");
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--select",
            "cube:1",
            "--out",
            o,
        ],
        "cube",
    );
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--select",
            "box:0,0,0,1",
            "--out",
            o,
        ],
        "6 numbers",
    );
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--select",
            "box:1,0,0,0,1,1",
            "--out",
            o,
        ],
        "lower corner",
    );
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--select",
            "sphere:0,0,0,-1",
            "--out",
            o,
        ],
        "radius",
    );
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--select",
            "sphere:a,0,0,1",
            "--out",
            o,
        ],
        "not a number",
    );
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--select",
            "plane:0,0,0,1",
            "--out",
            o,
        ],
        "normal",
    );
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--select",
            "ids:/nonexistent/ids",
            "--out",
            o,
        ],
        "ids",
    );
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--ascii",
            "--out",
            o,
        ],
        "--ascii",
    );
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--out",
            "/nonexistent/dir/x.vtk",
        ],
        "/nonexistent/dir/x.vtk",
    );
    let ids = tmp("bad_ids.txt");
    std::fs::write(&ids, "3\n99\n").unwrap();
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--select",
            &format!("ids:{}", ids.display()),
            "--out",
            o,
        ],
        "99",
    );
    fails(&["mesh", "--format", "vtk", "--out", o], "no seeds");
    fails(
        &[
            "mesh",
            "--poisson",
            "10",
            "--format",
            "vtk",
            "--select",
            "sphere:5,5,5,0.1",
            "--out",
            o,
        ],
        "no cell selected",
    );
}
