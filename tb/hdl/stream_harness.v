// stream_harness: simulation-only wrapper (tb/, never synthesised) that streams whole frames through
// stereo_bm_core from memory, so that the cocotb test (tb/benches/stream.py) runs no Python on each clock.
//
// On a `load` pulse the input beats are read with $readmemh from the file named by +SBM_IN=<file>
// (default sbm_in.hex): one {tlast, tuser, right, left} word of 18 bits per beat. After `start` the
// harness streams n_in beats into the core and stores every output beat as
// {tnear, cycle[31:0], tlast, tuser, depth, disparity} (67 bits), and every obstacle record beat as
// {tlast, tdata[127:0]} (129 bits; the record stream is read with the pixel stream's backpressure). Once all n_in beats are in, at least n_out
// beats are out and the core has been idle for 8 clocks (so extra beats are caught too), or on a `dump`
// pulse (the cocotb test's timeout), it writes the `got` beats received with $writememh to
// +SBM_OUT=<file> (default sbm_out.hex), and the cycle at which each input beat was accepted to
// +SBM_IN_AT=<file> (default sbm_in_at.hex), the `recs` record beats to +SBM_REC=<file> (default
// sbm_rec.hex), and raises `done`. The cocotb test waits on `done` and scores
// the file. Cycle c is the clock edge at t0_ns + (c + 1) x the period.
// PROBE = 1 puts tb/hdl/sbm_probe.v between the core's output and the memory (waveform annotations and
// the test-only fault of debugging runs).
// The clock is generated here (period 2 x CLK_HALF_NS, `clk` is an output): the simulator schedules its
// edges itself, with no callback into cocotb on each edge (Verilator builds it with --timing).
// Idle cycles on the input and backpressure on the output come from two 32-bit LFSRs seeded from `seed`:
// a clock is held when the LFSR's low byte is below src_hold / snk_hold (0 = never, 64 = a quarter).
`default_nettype none
module stream_harness #(
    parameter integer MAX_WIDTH = 1024,
    parameter integer NDISP     = 64,
    parameter integer BLOCK     = 9,
    parameter integer PREFILTER = 1,
    parameter integer PREFILTER_SIZE = 9,
    parameter integer SUBPIXEL  = 1,
    parameter integer INCREMENTAL = 1,
    parameter integer AW        = 21,            // memory address bits: up to 2^AW beats in, and out
    parameter integer CLK_HALF_NS = 5,           // half the clock period (ns)
    parameter integer PROBE     = 0,             // 1 = sbm_probe's annotations and test-only fault (debug runs)
    parameter integer NBANDS    = 8,             // the core's obstacle column bands
    parameter integer MIN_DISP_MAX = 0,          // the core's largest minDisparity
    parameter integer MIN_DISP_MIN = 0,          // and its smallest
    parameter integer LR_CHECK  = 0,             // the core's left-right check
    parameter integer RW        = 14             // record memory address bits: up to 2^RW record beats
) (
    output reg         clk,
    input  wire        rst,
    input  wire        load,
    input  wire        start,
    input  wire        dump,
    input  wire [31:0] n_in,
    input  wire [31:0] n_out,
    input  wire [31:0] seed,
    input  wire [7:0]  src_hold,
    input  wire [7:0]  snk_hold,
    input  wire [11:0] cfg_width,
    input  wire [11:0] cfg_height,
    input  wire [5:0]  cfg_cap,
    input  wire [15:0] cfg_texture,
    input  wire [7:0]  cfg_uniqueness,
    input  wire [23:0] cfg_fb,
    input  wire [8:0]  cfg_min_disp,
    input  wire        cfg_lr_on,
    input  wire [7:0]  cfg_lr_max,
    input  wire [15:0] cfg_near,
    input  wire [23:0] cfg_min_pixels,
    input  wire [11:0] cfg_roi_x0,
    input  wire [11:0] cfg_roi_y0,
    input  wire [11:0] cfg_roi_x1,
    input  wire [11:0] cfg_roi_y1,
    input  wire [11:0] cfg_query_x,
    input  wire [11:0] cfg_query_y,
    output reg         done,
    output reg  [31:0] recs,                     // record beats received
    output reg  [31:0] cycles,
    output reg  [31:0] sent,
    output reg  [31:0] got,
    output reg  [31:0] in_cycles,                // clocks until the last input beat was accepted
    output reg  [63:0] t0_ns,                    // the time of the clock before cycle 0 ($time, ns)
    output wire [4:0]  status_err
);
    initial clk = 1'b0;
    always #(CLK_HALF_NS) clk = ~clk;

    localparam integer WORDS = 1 << AW;
    reg [17:0] in_mem  [0:WORDS-1];
    reg [66:0] out_mem [0:WORDS-1];
    reg [128:0] rec_mem [0:(1 << RW)-1];
    reg [31:0] in_at   [0:WORDS-1];             // the cycle at which each input beat was accepted
    reg [8*256-1:0] in_file, out_file, in_at_file, rec_file;
    initial begin
        if (!$value$plusargs("SBM_IN=%s", in_file)) in_file = "sbm_in.hex";
        if (!$value$plusargs("SBM_OUT=%s", out_file)) out_file = "sbm_out.hex";
        if (!$value$plusargs("SBM_IN_AT=%s", in_at_file)) in_at_file = "sbm_in_at.hex";
        if (!$value$plusargs("SBM_REC=%s", rec_file)) rec_file = "sbm_rec.hex";
    end
    always @(posedge clk) if (load) $readmemh(in_file, in_mem, 0, n_in - 1);

    reg        running;
    reg [3:0]  idle;
    reg [31:0] lfsr_s, lfsr_k;
    wire hold_s = lfsr_s[7:0] < src_hold;
    wire hold_k = lfsr_k[7:0] < snk_hold;

    wire [17:0] beat = in_mem[sent[AW-1:0]];
    wire        s_valid = running && (sent < n_in) && !hold_s;
    wire        s_ready;
    wire [31:0] m_data, core_data;
    wire        m_valid, m_user, m_last, m_near;
    wire [127:0] r_data;
    wire        r_valid, r_last;
    wire        r_ready = running && !hold_k;
    wire        m_ready = running && !hold_k;
    wire        busy;

    stereo_bm_core #(.MAX_WIDTH(MAX_WIDTH), .NDISP(NDISP), .BLOCK(BLOCK), .PREFILTER(PREFILTER),
                     .PREFILTER_SIZE(PREFILTER_SIZE), .INCREMENTAL(INCREMENTAL),
                     .SUBPIXEL(SUBPIXEL), .NBANDS(NBANDS), .MIN_DISP_MAX(MIN_DISP_MAX),
                     .MIN_DISP_MIN(MIN_DISP_MIN), .LR_CHECK(LR_CHECK)) dut (
        .clk(clk), .rst(rst),
        .s_axis_tdata(beat[15:0]), .s_axis_tvalid(s_valid), .s_axis_tready(s_ready),
        .s_axis_tuser(beat[16]), .s_axis_tlast(beat[17]),
        .m_axis_tdata(core_data), .m_axis_tvalid(m_valid), .m_axis_tready(m_ready),
        .m_axis_tuser(m_user), .m_axis_tlast(m_last), .m_axis_teof(), .m_axis_tnear(m_near),
        .m_rec_tdata(r_data), .m_rec_tvalid(r_valid), .m_rec_tready(r_ready), .m_rec_tlast(r_last),
        .cfg_near(cfg_near), .cfg_min_pixels(cfg_min_pixels), .cfg_roi_x0(cfg_roi_x0), .cfg_roi_y0(cfg_roi_y0),
        .cfg_roi_x1(cfg_roi_x1), .cfg_roi_y1(cfg_roi_y1), .cfg_query_x(cfg_query_x), .cfg_query_y(cfg_query_y),
        .rec_drop(),
        .cfg_width(cfg_width), .cfg_height(cfg_height), .cfg_cap(cfg_cap), .cfg_texture(cfg_texture),
        .cfg_uniqueness(cfg_uniqueness), .cfg_fb(cfg_fb), .cfg_min_disp(cfg_min_disp), .cfg_lr_on(cfg_lr_on), .cfg_lr_max(cfg_lr_max),
        .err_clear(1'b0), .status_err(status_err),
        .busy(busy));

    generate
        if (PROBE != 0) begin : g_probe
            sbm_probe #(.EXP_AW(AW), .NDISP(NDISP), .BLOCK(BLOCK), .PREFILTER(PREFILTER),
                        .PREFILTER_SIZE(PREFILTER_SIZE), .INCREMENTAL(INCREMENTAL), .LR_CHECK(LR_CHECK),
                        .MIN_DISP_MIN(MIN_DISP_MIN))
                probe (
                .clk(clk), .rst(rst),
                .s_valid(s_valid), .s_ready(s_ready), .s_user(beat[16]), .s_last(beat[17]),
                .m_data_core(core_data), .m_valid(m_valid), .m_ready(m_ready), .m_user(m_user), .m_last(m_last),
                .st_step(dut.st_step), .st_valid(dut.st_valid), .st_start(dut.st_start), .st_old(dut.st_old),
                .desc_w({4'd0, dut.desc_w}), .desc_push(dut.desc_push), .sad(dut.sad),
                .m_data(m_data));
        end else begin : g_plain
            assign m_data = core_data;
        end
    endgenerate

    always @(posedge clk) begin
        if (rst) begin
            running <= 1'b0; done <= 1'b0; sent <= 0; got <= 0; cycles <= 0; idle <= 0; in_cycles <= 0;
            recs <= 0;
            lfsr_s <= seed | 32'd1; lfsr_k <= ~seed | 32'd1;
        end else begin
            lfsr_s <= {lfsr_s[30:0], lfsr_s[31] ^ lfsr_s[21] ^ lfsr_s[1] ^ lfsr_s[0]};
            lfsr_k <= {lfsr_k[30:0], lfsr_k[31] ^ lfsr_k[21] ^ lfsr_k[1] ^ lfsr_k[0]};
            if (start && !running && !done) begin
                running <= 1'b1;
                t0_ns <= $time;
            end
            if (running) cycles <= cycles + 1;
            if (s_valid && s_ready) begin
                in_at[sent[AW-1:0]] <= cycles;
                sent <= sent + 1;
                in_cycles <= cycles + 1;
            end
            if (m_valid && m_ready && got < WORDS) begin
                out_mem[got[AW-1:0]] <= {m_near, cycles, m_last, m_user, m_data};
                got <= got + 1;
            end
            if (r_valid && r_ready && recs < (1 << RW)) begin
                rec_mem[recs[RW-1:0]] <= {r_last, r_data};
                recs <= recs + 1;
            end
            idle <= (running && sent >= n_in && got >= n_out && !busy && !m_valid && !r_valid) ? idle + 1 : 4'd0;
            if ((idle == 4'd8 || dump) && running) begin
                done <= 1'b1;
                running <= 1'b0;
                if (got != 0) $writememh(out_file, out_mem, 0, got - 1);
                if (sent != 0) $writememh(in_at_file, in_at, 0, sent - 1);
                if (recs != 0) $writememh(rec_file, rec_mem, 0, recs - 1);
            end
        end
    end
endmodule
`default_nettype wire
