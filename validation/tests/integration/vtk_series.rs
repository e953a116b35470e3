//! The ParaView output read back without ParaView: the raw appended blocks of `.vti` and
//! `.vtp` files are found through each `DataArray`'s offset, their UInt64 byte counts checked
//! against the array sizes (and against the next offset), and values compared with what was
//! written; `lbdem run` with `output.vtk_every` writes a `.pvd` series whose last disc snapshot
//! agrees with `series.csv`.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;
use validation::vtk::{self, Array, Encoding, Values};

/// A parsed XML VTK file: each array's name, type, component count and values.
#[derive(Debug)]
struct Parsed {
    header: String,
    arrays: BTreeMap<String, (String, usize, Vec<f64>)>,
}

fn attribute(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(tag[start..start + tag[start..].find('"')?].to_string())
}

/// Reads a binary (raw appended, UInt64 headers) or ASCII VTK file.
fn parse(bytes: &[u8]) -> Parsed {
    let marker = b"<AppendedData encoding=\"raw\">";
    let text_end = bytes.windows(marker.len()).position(|w| w == marker).unwrap_or(bytes.len());
    let header = String::from_utf8(bytes[..text_end].to_vec()).expect("the XML part is text");
    // The data start after the `_` that follows the marker.
    let base = (text_end < bytes.len()).then(|| {
        text_end + marker.len() + bytes[text_end + marker.len()..].iter().position(|&b| b == b'_').unwrap() + 1
    });
    let mut arrays = BTreeMap::new();
    let mut blocks: Vec<(usize, usize)> = Vec::new();
    for piece in header.split("<DataArray").skip(1) {
        let tag = &piece[..piece.find('>').unwrap()];
        let name = attribute(tag, "Name").unwrap();
        let kind = attribute(tag, "type").unwrap();
        let components: usize = attribute(tag, "NumberOfComponents").unwrap().parse().unwrap();
        let values: Vec<f64> = match attribute(tag, "format").unwrap().as_str() {
            "appended" => {
                let offset: usize = attribute(tag, "offset").unwrap().parse().unwrap();
                let at = base.expect("appended arrays need an AppendedData block") + offset;
                let count = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
                assert_eq!(count % 8, 0, "{name}: byte count {count}");
                blocks.push((offset, count));
                bytes[at + 8..at + 8 + count]
                    .chunks(8)
                    .map(|c| {
                        let b: [u8; 8] = c.try_into().unwrap();
                        if kind == "Int64" {
                            i64::from_le_bytes(b) as f64
                        } else {
                            f64::from_le_bytes(b)
                        }
                    })
                    .collect()
            }
            "ascii" => {
                let body = &piece[piece.find('>').unwrap() + 1..piece.find("</DataArray>").unwrap()];
                body.split_whitespace().map(|v| v.parse().unwrap()).collect()
            }
            f => panic!("format {f}"),
        };
        arrays.insert(name, (kind, components, values));
    }
    // Blocks follow one another: each offset is the previous one plus 8 + its byte count.
    for w in blocks.windows(2) {
        assert_eq!(w[1].0, w[0].0 + 8 + w[0].1, "offsets {blocks:?}");
    }
    if let (Some(base), Some(last)) = (base, blocks.last()) {
        let tail = &bytes[base + last.0 + 8 + last.1..];
        // Nothing but the closing tags after the last block: the counts cover all the data.
        assert_eq!(
            String::from_utf8_lossy(tail).split_whitespace().collect::<Vec<_>>(),
            ["</AppendedData>", "</VTKFile>"]
        );
    }
    Parsed { header, arrays }
}

#[test]
fn image_data_reads_back_in_both_encodings() {
    let (nx, ny) = (5, 3);
    let density: Vec<f64> = (0..nx * ny).map(|k| 1000.0 + k as f64 * 0.125).collect();
    let velocity: Vec<f64> = (0..nx * ny).flat_map(|k| [k as f64 * 1e-3, -(k as f64) * 2e-3, 0.0]).collect();
    let arrays = [
        Array { name: "density", components: 1, values: Values::F64(&density) },
        Array { name: "velocity", components: 3, values: Values::F64(&velocity) },
    ];
    for encoding in [Encoding::Binary, Encoding::Ascii] {
        let p = parse(&vtk::image_data(nx, ny, 0.01, &arrays, encoding));
        assert!(p.header.contains("WholeExtent=\"0 4 0 2 0 0\"") && p.header.contains("Spacing=\"0.01 0.01 0.01\""));
        assert!(p.header.contains("Origin=\"0.005 0.005 0\""), "{}", p.header);
        assert_eq!(p.header.contains("header_type=\"UInt64\""), encoding == Encoding::Binary);
        let (kind, c, rho) = &p.arrays["density"];
        assert_eq!((kind.as_str(), *c, rho.len()), ("Float64", 1, nx * ny));
        let (_, c, u) = &p.arrays["velocity"];
        assert_eq!((*c, u.len()), (3, 3 * nx * ny));
        // Binary is exact; ASCII keeps ten significant digits.
        let tolerance = if encoding == Encoding::Binary { 0.0 } else { 1e-9 };
        for k in [0, 7, nx * ny - 1] {
            assert!((rho[k] - density[k]).abs() <= tolerance * density[k], "{encoding:?} {k}");
            assert!((u[3 * k + 1] - velocity[3 * k + 1]).abs() <= tolerance * velocity[3 * k + 1].abs(), "{k}");
        }
    }
}

#[test]
fn disc_points_read_back_with_their_vertices() {
    let at = [[0.01, 0.02], [0.03, 0.04], [0.05, 0.06]];
    let radius = [0.001, 0.002, 0.003];
    let arrays = [Array { name: "radius", components: 1, values: Values::F64(&radius) }];
    let p = parse(&vtk::points(&at, &arrays, Encoding::Binary));
    assert!(p.header.contains("NumberOfPoints=\"3\" NumberOfVerts=\"3\""));
    assert_eq!(p.arrays["radius"].2, radius);
    assert_eq!(p.arrays["Points"].2, vec![0.01, 0.02, 0.0, 0.03, 0.04, 0.0, 0.05, 0.06, 0.0]);
    assert_eq!(p.arrays["connectivity"].0, "Int64");
    assert_eq!(p.arrays["connectivity"].2, vec![0.0, 1.0, 2.0]);
    assert_eq!(p.arrays["offsets"].2, vec![1.0, 2.0, 3.0]);
}

#[test]
fn lbdem_run_writes_a_paraview_series_that_agrees_with_the_csv() {
    let dir = std::env::temp_dir().join(format!("lbdem-vtk-series-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/settling-paper.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    // 20 steps of 3.6e-5 s, a snapshot every 5 and a CSV row every 10.
    v["duration"] = serde_json::json!(20.0 * 3.6e-5);
    v["output"] = serde_json::json!({"every": 10.0 * 3.6e-5, "vtk_every": 5.0 * 3.6e-5, "vtk": true});
    let scene = dir.join("s.json");
    std::fs::write(&scene, v.to_string()).unwrap();
    let out: PathBuf = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_lbdem")).arg("run").arg(&scene).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (pvd, stem, ext) in [("fluid.pvd", "fluid", "vti"), ("discs.pvd", "discs", "vtp")] {
        let c = std::fs::read_to_string(out.join(pvd)).unwrap();
        let files: Vec<String> = c.split("file=\"").skip(1).map(|s| s[..s.find('"').unwrap()].to_string()).collect();
        let expected: Vec<String> = [0, 5, 10, 15, 20].iter().map(|n| format!("vtk/{stem}_{n:010}.{ext}")).collect();
        assert_eq!(files, expected, "{pvd}");
        assert!(c.contains("timestep=\"7.2e-4\""), "{c}");
        assert!(files.iter().all(|f| out.join(f).exists()));
    }
    let fluid = parse(&std::fs::read(out.join("vtk/fluid_0000000020.vti")).unwrap());
    let rho = &fluid.arrays["density"].2;
    assert_eq!(rho.len(), 30 * 650);
    assert!(rho.iter().all(|r| (r - 1000.0).abs() < 1.0), "water at rest stays within 0.1 % of 1000 kg/m³");
    // The disc's last snapshot against the CSV's last row (nine significant digits there).
    let discs = parse(&std::fs::read(out.join("vtk/discs_0000000020.vtp")).unwrap());
    let csv = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    let col = |name: &str| last[header.iter().position(|h| *h == name).unwrap()];
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-8 * b.abs().max(1e-30);
    assert_eq!(discs.arrays["radius"].2, vec![0.006]);
    assert!(close(discs.arrays["Points"].2[1], col("disc0_y_m")));
    assert!(close(discs.arrays["velocity"].2[1], col("disc0_vy_m_s")));
    assert!(close(discs.arrays["force"].2[1], col("disc0_fy_hydro_n")));
    assert!(close(discs.arrays["angular_velocity"].2[0], col("disc0_omega_rad_s")));
    // The final fields are binary too.
    assert!(parse(&std::fs::read(out.join("fields.vti")).unwrap()).header.contains("header_type=\"UInt64\""));
    let _ = std::fs::remove_dir_all(dir);
}
