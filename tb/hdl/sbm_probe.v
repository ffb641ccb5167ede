// sbm_probe: simulation-only annotations of stereo_bm_core's streams for the waveform, and a test-only
// fault. It sits in the testbench's wrappers (tb/hdl/core_probe.v, tb/hdl/stream_harness.v), never in
// rtl/ and never in synthesis.
//
// Annotations (plain signals, so that a viewer shows them as numbers and a search finds them):
//   in_x, in_y, in_frame     the raster position of the beat offered at s_axis now (tuser starts frame
//                            in_frame at (0, 0); tlast ends a line); frames count from 0
//   out_x, out_y, out_frame  the same for the beat offered at m_axis
//   exp_disp, exp_depth      the model's disparity (1/16 px) and depth for the output beat, read from
//                            +SBM_EXPECTED=<file> ($readmemh, one {depth, disparity} word per output beat
//                            of the run, all frames back to back); 0 without the file
//   mismatch                 the output beat is transferred (tvalid and tready) and differs from exp_*
//   out_n                    output beats transferred so far (the index into the expected beats)
//   stage_*_x, _y            the centre that each datapath stage holds: the core's step enable and step
//                            flags (hierarchical references to the core's st_step, st_valid, st_start, st_old) move a
//                            centre counter through delay lines of the stage latencies
//                            (rtl/sbm_pipeline.vh), so a reader sees which pixel every stage works on;
//                            all ones where a stage holds no valid centre
// Fault (test-only): with +SBM_FAULT_FRAME=<f> +SBM_FAULT_X=<x> +SBM_FAULT_Y=<y> the output beat at that position has its disparity's
// bit 4 inverted (1 px off) on its way to the testbench, so the scoreboard sees a mismatch at a known
// pixel and the dump shows the cause at the core's port (m_axis_tdata) and after it (m_data).
// Latency: none (combinational on the output data); the counters are registered.
`default_nettype none
module sbm_probe #(
    parameter integer EXP_AW = 12,      // address bits of the expected-beat memory: up to 2^EXP_AW beats
    parameter integer NDISP  = 64,      // the core's parameters: the valid centres' columns and the latencies
    parameter integer BLOCK  = 9,
    parameter integer PREFILTER = 1,
    parameter integer PREFILTER_SIZE = 9,   // (PREFILTER = 2: the normalized prefilter's stages)
    parameter integer INCREMENTAL = 1,
    parameter integer LR_CHECK = 0,     // the left-right check built in: the cost's lead and the check's stage
    parameter integer MIN_DISP_MIN = 0, // below 0: the border datapath (the cost's lead) is built in
    parameter integer SW = $clog2(BLOCK * BLOCK * ((PREFILTER != 0) ? 126 : 255) + 1)   // SAD bits (the core's)
) (
    input  wire        clk,
    input  wire        rst,
    input  wire        s_valid,
    input  wire        s_ready,
    input  wire        s_user,
    input  wire        s_last,
    input  wire [31:0] m_data_core,
    input  wire        m_valid,
    input  wire        m_ready,
    input  wire        m_user,
    input  wire        m_last,
    input  wire        st_step,         // the core's step (sbm_input_ctrl), for the stage annotations
    input  wire        st_valid,
    input  wire        st_start,
    input  wire        st_old,
    input  wire [15:0] desc_w,           // the frame descriptor the core pushes at a frame's start
    input  wire        desc_push,
    input  wire [NDISP*SW-1:0] sad,     // the core's SAD vector (the cost stage's output, lane d = disparity d)
    output wire [31:0] m_data           // m_data_core, with the planted fault
);
`include "sbm_pipeline.vh"
    // ---- positions of the offered beats
    reg [15:0] in_cx, in_cy, in_cf, out_cx, out_cy, out_cf;
    reg        in_started, out_started;
    wire [15:0] in_x     = s_user ? 16'd0 : in_cx;
    wire [15:0] in_y     = s_user ? 16'd0 : in_cy;
    wire [15:0] in_frame = s_user ? (in_started ? in_cf + 16'd1 : 16'd0) : in_cf;
    wire [15:0] out_x     = m_user ? 16'd0 : out_cx;
    wire [15:0] out_y     = m_user ? 16'd0 : out_cy;
    wire [15:0] out_frame = m_user ? (out_started ? out_cf + 16'd1 : 16'd0) : out_cf;
    always @(posedge clk) begin
        if (rst) begin
            in_cx <= 0; in_cy <= 0; in_cf <= 0; in_started <= 1'b0;
        end else if (s_valid && s_ready) begin
            in_cf <= in_frame; in_started <= in_started || s_user;
            in_cx <= s_last ? 16'd0 : in_x + 16'd1;
            in_cy <= s_last ? in_y + 16'd1 : in_y;
        end
        if (rst) begin
            out_cx <= 0; out_cy <= 0; out_cf <= 0; out_started <= 1'b0;
        end else if (m_valid && m_ready) begin
            out_cf <= out_frame; out_started <= out_started || m_user;
            out_cx <= m_last ? 16'd0 : out_x + 16'd1;
            out_cy <= m_last ? out_y + 16'd1 : out_y;
        end
    end

    // ---- the model's output and the mismatch flag
    reg [31:0] exp_mem [0:(1 << EXP_AW) - 1];
    reg [8*512-1:0] exp_file;
    reg        have_exp;
    reg [31:0] out_n;
    initial begin
        have_exp = $value$plusargs("SBM_EXPECTED=%s", exp_file);
        if (have_exp) $readmemh(exp_file, exp_mem);
    end
    always @(posedge clk)
        if (rst) out_n <= 0;
        else if (m_valid && m_ready) out_n <= out_n + 1;
    wire [31:0] exp_beat  = have_exp ? exp_mem[out_n[EXP_AW-1:0]] : 32'd0;
    /* verilator lint_off UNUSEDSIGNAL */   // the annotations are read by the waveform viewer only
    wire signed [15:0] exp_disp = exp_beat[15:0];
    wire [15:0] exp_depth = exp_beat[31:16];
    wire signed [15:0] out_disp  = m_data[15:0];
    wire [15:0] out_depth = m_data[31:16];
    wire        mismatch  = have_exp && m_valid && m_ready && (m_data != exp_beat);
    /* verilator lint_on UNUSEDSIGNAL */

    // ---- four cost lanes, chosen by +SBM_LANE0..3=<disparity> (make debug: the expected and the received
    // disparity and their neighbours); lane_sad_k is that disparity's SAD at the cost stage's output
    integer lane_d0, lane_d1, lane_d2, lane_d3;
    initial begin
        if (!$value$plusargs("SBM_LANE0=%d", lane_d0)) lane_d0 = 0;
        if (!$value$plusargs("SBM_LANE1=%d", lane_d1)) lane_d1 = 0;
        if (!$value$plusargs("SBM_LANE2=%d", lane_d2)) lane_d2 = 0;
        if (!$value$plusargs("SBM_LANE3=%d", lane_d3)) lane_d3 = 0;
        if (lane_d0 < 0 || lane_d0 >= NDISP) lane_d0 = 0;
        if (lane_d1 < 0 || lane_d1 >= NDISP) lane_d1 = 0;
        if (lane_d2 < 0 || lane_d2 >= NDISP) lane_d2 = 0;
        if (lane_d3 < 0 || lane_d3 >= NDISP) lane_d3 = 0;
    end
    /* verilator lint_off UNUSEDSIGNAL */
    wire [SW-1:0] lane_sad0 = sad[lane_d0 * SW +: SW], lane_sad1 = sad[lane_d1 * SW +: SW],
                  lane_sad2 = sad[lane_d2 * SW +: SW], lane_sad3 = sad[lane_d3 * SW +: SW];
    /* verilator lint_on UNUSEDSIGNAL */

    // ---- the planted fault
    integer f_frame, f_x, f_y;
    initial begin
        if (!$value$plusargs("SBM_FAULT_FRAME=%d", f_frame)) f_frame = -1;
        if (!$value$plusargs("SBM_FAULT_X=%d", f_x)) f_x = -1;
        if (!$value$plusargs("SBM_FAULT_Y=%d", f_y)) f_y = -1;
    end
    wire fault_here = (f_frame >= 0) && ({16'd0, out_frame} == f_frame) && ({16'd0, out_x} == f_x)
                      && ({16'd0, out_y} == f_y);
    assign m_data = fault_here ? (m_data_core ^ 32'h10) : m_data_core;

    // ---- the centre each datapath stage holds: a step with st_valid completes the next valid centre of
    // the frame (raster order over OpenCV's valid region, columns [X0, W - R)), frame widths from the
    // core's descriptor. The centre enters the datapath three clocks after its step (the step registers and
    // the enable tree), then advances one stage per step.
    localparam integer R = BLOCK / 2;
    localparam integer X0 = NDISP - 1 + R;
    localparam integer LAT_W = sbm_lat_pf(PREFILTER, PREFILTER_SIZE) + SBM_LAT_W;
    localparam integer LAT_C = sbm_lat_c(INCREMENTAL, BLOCK) + sbm_lat_lr_lead((LR_CHECK != 0 || MIN_DISP_MIN < 0) ? 1 : 0, BLOCK);
    localparam integer LAT_D = sbm_lat_d(NDISP);
    localparam integer LAT_L = (LR_CHECK != 0) ? sbm_lat_lr(NDISP) : 0;
    localparam integer LAT_Z = SBM_LAT_Z;
    localparam integer DEPTH = LAT_W + LAT_C + LAT_D + LAT_L + LAT_Z;
    reg [15:0] c_x, c_y, c_w, next_w;
    reg        pend;                    // a frame started whose first valid centre has not come yet
    wire       first = pend && !st_old; // a valid step of the new frame (st_old: of the frame before)
    wire [15:0] cx_now = first ? X0[15:0] : c_x;
    wire [15:0] cy_now = first ? R[15:0] : c_y;
    wire [15:0] w_now  = first ? next_w : c_w;
    always @(posedge clk) begin
        if (desc_push) next_w <= desc_w;
        if (rst) begin
            c_x <= X0[15:0]; c_y <= R[15:0]; c_w <= 0; pend <= 1'b0;
        end else if (st_step) begin
            if (st_valid) begin
                c_w <= w_now;
                if (cx_now + 16'd1 >= w_now - R[15:0]) begin c_x <= X0[15:0]; c_y <= cy_now + 16'd1; end
                else begin c_x <= cx_now + 16'd1; c_y <= cy_now; end
                if (first) pend <= 1'b0;
            end
            if (st_start) pend <= 1'b1;
        end
    end
    // the step's centre two clocks on, beside the core's d_* registers and its enable tree's leaves: the
    // datapath's first registers load it at the next enabled edge
    reg [31:0] s1, s2;
    reg        e1, e2;
    always @(posedge clk) begin
        s1 <= (st_step && st_valid) ? {cy_now, cx_now} : 32'hFFFF_FFFF; e1 <= st_step && !rst;
        s2 <= s1; e2 <= e1;
    end
    // the delay lines as one ring of the last DEPTH step centres (one write per step, not a shift)
    localparam integer PW = $clog2(DEPTH + 1);
    localparam integer D_W_I = LAT_W, D_C_I = LAT_W + LAT_C, D_D_I = LAT_W + LAT_C + LAT_D, D_Z_I = DEPTH;
    localparam integer D_L_I = D_D_I + LAT_L;
    localparam [PW-1:0] D_W = D_W_I[PW-1:0], D_C = D_C_I[PW-1:0], D_D = D_D_I[PW-1:0], D_Z = D_Z_I[PW-1:0];
    localparam [PW-1:0] D_L = D_L_I[PW-1:0];
    reg [31:0]   ring [0:(1 << PW) - 1];
    reg [PW-1:0] wp;
    integer k;
    initial for (k = 0; k < (1 << PW); k = k + 1) ring[k] = 32'hFFFF_FFFF;
    always @(posedge clk)
        if (rst) wp <= 0;
        else if (e2) begin
            ring[wp] <= s2;
            wp <= wp + 1'b1;
        end
    // ring[wp - k] holds the centre k enabled edges into the datapath; the read addresses, wrapped in PW bits (an index expression of its own would not be)
    wire [PW-1:0] i_w = wp - D_W, i_c = wp - D_C, i_d = wp - D_D, i_l = wp - D_L, i_z = wp - D_Z;
    wire [31:0] at_step   = s2;
    wire [31:0] at_window = ring[i_w];    // the centre LAT_W steps ago: the window stage's output
    wire [31:0] at_cost   = ring[i_c];
    wire [31:0] at_decide = ring[i_d];
    wire [31:0] at_check  = ring[i_l];    // the left-right check's output (the decision's without it)
    wire [31:0] at_depth  = ring[i_z];
    /* verilator lint_off UNUSEDSIGNAL */
    wire [15:0] stage_step_x = at_step[15:0],     stage_step_y = at_step[31:16];
    wire [15:0] stage_window_x = at_window[15:0], stage_window_y = at_window[31:16];
    wire [15:0] stage_cost_x = at_cost[15:0],     stage_cost_y = at_cost[31:16];
    wire [15:0] stage_decide_x = at_decide[15:0], stage_decide_y = at_decide[31:16];
    wire [15:0] stage_check_x = at_check[15:0],   stage_check_y = at_check[31:16];
    wire [15:0] stage_depth_x = at_depth[15:0],   stage_depth_y = at_depth[31:16];
    /* verilator lint_on UNUSEDSIGNAL */
endmodule
`default_nettype wire
