"""The plotting example writes a PNG of a real flight."""
import plot_trial


def test_plot_example_writes_a_png(tmp_path):
    out = tmp_path / "forest.png"
    s = plot_trial.main(str(out))
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
    assert s["outcome"] in ("success", "timeout", "collision", "out_of_bounds")
