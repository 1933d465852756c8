"""CSV output: every number reads back to the same double, written in its shortest form."""

import numpy as np

from pedaling.tables import CSV_BLOCK_ROWS, read_numeric_csv, write_csv_atomic


def test_written_numbers_read_back_bit_for_bit_in_their_shortest_form(tmp_path):
    rng = np.random.default_rng(5)
    rows = CSV_BLOCK_ROWS + 7  # more than one formatting block
    data = rng.normal(size=(rows, 3)) * 10.0 ** rng.integers(-300, 300, (rows, 3))
    data[:4] = [[0.6, 0.1, 1 / 3], [-0.0, 1e-320, 2.0**60], [1.0, -2.5, 360.0], [5e-324, 1.7976931348623157e308, 0.0]]
    path = tmp_path / "numbers.csv"
    write_csv_atomic(path, ["a", "b", "c"], data)
    back = read_numeric_csv(path, required=("a", "b", "c"))
    np.testing.assert_array_equal(np.column_stack([back[c] for c in "abc"]), data)
    lines = path.read_text().splitlines()
    assert len(lines) == rows + 1
    assert lines[1] == "0.6,0.1,0.3333333333333333"


def test_columns_are_written_block_by_block_with_progress(tmp_path):
    columns = [np.arange(5000.0), np.linspace(0.0, 1.0, 5000)]
    calls = []
    path = tmp_path / "columns.csv"
    write_csv_atomic(path, ["k", "x"], columns, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(2000, 5000), (4000, 5000), (5000, 5000)]
    back = read_numeric_csv(path, required=("k", "x"))
    np.testing.assert_array_equal(back["k"], columns[0])
    np.testing.assert_array_equal(back["x"], columns[1])
