"""synth.slow_nets reads a detailed nextpnr report: endpoints grouped by register, latest first."""
from __future__ import annotations

import json

import pytest

from synth import slow_nets


def net(name: str, sinks: list[tuple[str, float]]) -> dict:
    return {"net": name, "driver": "d", "port": "Q", "event": "posedge clk",
            "endpoints": [{"cell": c, "port": "M", "event": "posedge clk", "delay": [d / 2, d]} for c, d in sinks]}


def test_register_name_strips_the_packing_suffixes():
    assert slow_nets.register_name("u_core.u_out.in_e_TRELLIS_FF_Q") == "u_core.u_out.in_e"
    assert slow_nets.register_name("u_core.u_dec.pl1_TRELLIS_FF_Q_3") == "u_core.u_dec.pl1"
    assert slow_nets.register_name("u_core.g_inc.u_ram.g_slice[3].mem.0.0_DP16KD") == \
        "u_core.g_inc.u_ram.g_slice[3].mem.0.0"
    assert slow_nets.register_name("plain") == "plain"


def test_summary_groups_bits_and_orders_by_latest_arrival(tmp_path):
    nets = [net("a[0]", [("u.a_TRELLIS_FF_Q", 7.0)]), net("a[1]", [("u.a_TRELLIS_FF_Q_1", 5.0)]),
            net("b", [("u.b_TRELLIS_FF_Q", 9.5), ("u.c_TRELLIS_FF_Q", 1.0)])]
    text = slow_nets.summarise(nets, min_ns=3.0, top=10)
    rows = [line.split() for line in text.splitlines()]
    table = [r for r in rows if r and r[0] in ("u.a", "u.b", "u.c")]
    assert [r[0] for r in table] == ["u.b", "u.a"]             # u.c (1 ns) is below --min-ns
    assert table[1][1:] == ["2", "7.00", "6.00"]              # two bits, worst 7, mean 6
    assert "3 endpoints in 2 registers" in text
    path = tmp_path / "r.json"
    path.write_text(json.dumps({"critical_paths": [], "fmax": {}}))
    with pytest.raises(SystemExit, match="--detailed"):
        slow_nets.load_nets(path)
    path.write_text(json.dumps({"detailed_net_timings": []}))
    with pytest.raises(SystemExit, match="only after routing"):
        slow_nets.load_nets(path)
    with pytest.raises(SystemExit, match="not found"):
        slow_nets.load_nets(tmp_path / "missing.json")


def test_modules_fold_generate_indices_and_count_late_endpoints():
    assert slow_nets.module_name("u_core.g_inc.u_cost.g_grp[2].u_cols.g_slice[8].mem.0.0_DP16KD") == \
        "u_core.g_inc.u_cost"
    assert slow_nets.module_name("u_core.u_dec.u_min.g_lvl[1].g_node[20].vn_TRELLIS_FF_Q_7", depth=5) == \
        "u_core.u_dec.u_min.g_lvl[].g_node[]"
    assert slow_nets.module_name("top_reg_TRELLIS_FF_Q") == "(top)"
    nets = [net("a", [("u.x.g[1].r_TRELLIS_FF_Q", 8.0), ("u.x.g[2].r_TRELLIS_FF_Q", 7.0)]),
            net("b", [("u.y.s_TRELLIS_FF_Q", 9.0), ("u.y.t_TRELLIS_FF_Q", 2.0)])]
    rows = [r.split() for r in slow_nets.by_module(nets, min_ns=6.5, depth=2, top=10)[1:]]
    assert rows == [["u.x", "2", "67%", "8.00"], ["u.y", "1", "33%", "9.00"]]   # most endpoints first


def test_critical_path_lists_routed_hops_with_their_length():
    hop = {"type": "routing", "delay": 4.1, "from": {"cell": "a_TRELLIS_FF_Q", "loc": [114, 45]},
           "to": {"cell": "b_TRELLIS_FF_Q_1", "loc": [18, 45]}}
    report = {"critical_paths": [
        {"from": "<async>", "to": "posedge clk", "path": [hop]},
        {"from": "posedge clk", "to": "posedge clk",
         "path": [{"type": "clk-to-q", "delay": 0.4, "from": {}, "to": {}}, hop,
                  {"type": "routing", "delay": 0.0, "from": {}, "to": {}}]}]}
    lines = slow_nets.critical_path(report)
    assert lines[0].startswith("critical path (4.50 ns")
    assert len(lines) == 2 and "96 tiles" in lines[1] and "(114, 45) -> b (18, 45)" in lines[1]
    assert slow_nets.critical_path({"critical_paths": []}) == []
