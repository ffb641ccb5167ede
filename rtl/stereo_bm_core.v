// stereo_bm_core: streaming SAD block-matching stereo disparity, bit-exact with OpenCV's StereoBM
// (speckle filter off; minDisparity MIN_DISP_MIN .. MIN_DISP_MAX; the left-right check with LR_CHECK = 1)
// with PREFILTER = 1 (xsobel) or 2 (normalized response), or the plain SAD of raw intensities when
// PREFILTER = 0. Disparities cfg_min_disp .. cfg_min_disp + NDISP - 1 are searched; the right view's
// prefiltered row reaches the cost cfg_min_disp columns late, or the left view's -cfg_min_disp columns late
// for a negative one (sbm_mind_shift), and the decision's disparity is offset by it (sbm_depth).
//
// In:  AXI4-Stream video, tdata = {right[7:0], left[7:0]} gray pixels, tuser = start of frame,
//      tlast = end of line. Run-time cfg_* inputs are sampled at each start of frame (two clocks before its
//      first beat is accepted: that beat waits two clocks while they are registered twice).
// Out: AXI4-Stream video, one beat per input pixel with the same width x height framing (tuser = start of
//      frame, tlast = end of line, and the side-band teof = the frame's last beat):
//      tdata[15:0]  = int16 disparity in 1/16 pixel (4 fractional bits), (minD - 1) * 16 = invalid (-16 for
//                     minD = 0), minD = cfg_min_disp; the valid region is [max(0, maxD) + BLOCK/2,
//                     min(W - BLOCK/2, W + minD)) x [BLOCK/2, H - BLOCK/2), maxD = minD + NDISP - 1;
//      tdata[31:16] = depth Z = round(16 * cfg_fb / disparity), unsigned 16 bits, saturating at 65535,
//                     0 = no depth (invalid or zero disparity), from a pipelined divider (sbm_depth).
//      m_axis_tnear (a side-band beside tdata): the pixel is "too close" (sbm_obstacles: its depth is valid,
//      below cfg_near, and it lies in the region of interest).
// Records: m_rec_* (AXI4-Stream, 128-bit beats, sbm_pipeline.vh SBM_REC_*): per output frame, NBANDS band
//      records (the nearest counted pixel of each column band, the pixels nearer than cfg_near, blocked)
//      and a frame record (tlast) with the frame number, the pixels counted, the nearest band and the query
//      point's disparity and depth, a few clocks after the frame's last pixel (sbm_obstacles). The pixel
//      stream never waits for the record reader; a frame that ends while the record reader has not taken
//      the records of the frame before loses its records (rec_drop pulses).
// Throughput: one pixel per clock sustained, every disparity evaluated in parallel. The input stalls only
//      on output backpressure (through a FIFO_DEPTH result FIFO), and for about one row at the end of a
//      frame that is not followed within FLUSH_WAIT cycles by a frame of the same width and minDisparity, and for two
//      clocks at each start of frame.
// Cost: INCREMENTAL = 0 (sbm_cost) sums each disparity's BLOCK x BLOCK window with adder trees: BLOCK
//      absolute differences per disparity and clock, little RAM. INCREMENTAL = 1 (sbm_cost_inc) keeps the
//      column sums of every disparity in block RAM (MAX_WIDTH x (NDISP x CW + TCW) bits) and updates them
//      with the row that enters and the row that leaves (sbm_rowhist): two absolute differences per
//      disparity and clock. Both give the same outputs.
// Latency: LAT_PIPE steps (sbm_pipeline.vh: sbm_lat_pipe; the table in docs/architecture.md), plus four
//      clocks (the step registered three times on its way to the datapath, the push registered), from the
//      input pixel that completes a window to its result entering the output FIFO; a centre completes
//      BLOCK/2 + 1 rows and columns after it arrives.
// Reset: rst is synchronous and registered inside (the core leaves reset one clock after rst falls;
//      s_axis_tready is low in reset).
// Faults: see sbm_input_ctrl (status bits); every started frame yields exactly width x height outputs.
`default_nettype none
module stereo_bm_core #(
    parameter integer MAX_WIDTH  = 640,   // largest line width (line-buffer depth)
    parameter integer NDISP      = 64,    // disparities minD .. minD + NDISP-1, >= 2
    parameter integer MIN_DISP_MAX = 0,   // the largest cfg_min_disp, 0 .. 255 (its shift buffer's depth)
    parameter integer MIN_DISP_MIN = 0,   // the smallest, -255 .. 0; below 0 builds the border datapath
                                          // (INCREMENTAL = 1, NDISP > BLOCK/2), as LR_CHECK = 1 does
    parameter integer BLOCK      = 9,     // odd block size, 3 .. 21
    parameter integer PREFILTER  = 1,     // 1 = xsobel (OpenCV), 2 = normalized response (OpenCV), 0 = none
    parameter integer PREFILTER_SIZE = 9, // preFilterSize of the normalized prefilter, odd 5 .. 21
    parameter integer SUBPIXEL   = 1,     // 1 = OpenCV sub-pixel refinement, 0 = integer disparity * 16
    parameter integer DIM_W      = 12,    // width of cfg_width / cfg_height
    parameter integer FIFO_DEPTH = 32,    // result FIFO (power of two)
    parameter integer FLUSH_WAIT = 16,    // cycles to wait for a next frame to overlap the flush with
    parameter integer INCREMENTAL = 1,    // 1 = column sums kept in block RAM (sbm_cost_inc), 0 = full trees
    parameter integer NBANDS     = 8,     // obstacle column bands (sbm_obstacles), a power of two 1 .. 16
    parameter integer LR_CHECK   = 0      // 1 = OpenCV's left-right check built in (cfg_lr_on, cfg_lr_max;
                                          // INCREMENTAL = 1, NDISP > BLOCK/2)
) (
    input  wire             clk,
    input  wire             rst,
    input  wire [15:0]      s_axis_tdata,
    input  wire             s_axis_tvalid,
    output wire             s_axis_tready,
    input  wire             s_axis_tuser,
    input  wire             s_axis_tlast,
    output wire [31:0]      m_axis_tdata,
    output wire             m_axis_tvalid,
    input  wire             m_axis_tready,
    output wire             m_axis_tuser,
    output wire             m_axis_tlast,
    output wire             m_axis_teof,    // with the last beat of a frame (a side-band beside tlast)
    output wire             m_axis_tnear,   // the beat's pixel is too close (a side-band beside tdata)
    output wire [127:0]     m_rec_tdata,    // obstacle records
    output wire             m_rec_tvalid,
    input  wire             m_rec_tready,
    output wire             m_rec_tlast,    // with each frame's frame record
    input  wire [DIM_W-1:0] cfg_width,
    input  wire [DIM_W-1:0] cfg_height,
    input  wire [5:0]       cfg_cap,        // 1 .. 63 (xsobel clamp)
    input  wire [15:0]      cfg_texture,    // texture threshold (xsobel only)
    input  wire [7:0]       cfg_uniqueness, // uniqueness ratio in percent, 0 = off
    input  wire [23:0]      cfg_fb,         // focal length (px) x baseline (depth unit), for depth
    input  wire [8:0]       cfg_min_disp,   // minDisparity (two's complement), MIN_DISP_MIN .. MIN_DISP_MAX
                                            // (outside: a configuration error)
    input  wire             cfg_lr_on,      // the left-right check (disp12MaxDiff >= 0); LR_CHECK = 0 builds: a
                                            // configuration error
    input  wire [7:0]       cfg_lr_max,     // its disp12MaxDiff, 0 .. 255
    input  wire [15:0]      cfg_near,       // obstacles: the "too close" depth (depth unit)
    input  wire [23:0]      cfg_min_pixels, // obstacles: pixels nearer than cfg_near that block a band
    input  wire [DIM_W-1:0] cfg_roi_x0,     // obstacles: the region of interest [x0, x1) x [y0, y1)
    input  wire [DIM_W-1:0] cfg_roi_y0,
    input  wire [DIM_W-1:0] cfg_roi_x1,
    input  wire [DIM_W-1:0] cfg_roi_y1,
    input  wire [DIM_W-1:0] cfg_query_x,    // obstacles: the query point (its disparity and depth per frame)
    input  wire [DIM_W-1:0] cfg_query_y,
    input  wire             err_clear,
    output wire [4:0]       status_err,     // sticky: {orphan, sof, long, short, cfg}
    output wire             rec_drop,       // a frame's obstacle records were dropped (a pulse)
    output wire             busy
);
`include "sbm_pipeline.vh"
    // The border datapath (BORDERS: the left-right check, or a negative minDisparity): every row runs
    // TAIL = BLOCK/2 steps past its width (sbm_input_ctrl), the line memories hold LINE = MAX_WIDTH + TAIL
    // columns, and the cost has its border lanes (sbm_cost_inc BR).
    localparam integer BORDERS = (LR_CHECK != 0 || MIN_DISP_MIN < 0) ? 1 : 0;
    localparam integer TAIL   = (BORDERS == 0) ? 0 : (PREFILTER == 2 && PREFILTER_SIZE / 2 > BLOCK / 2) ?
                                PREFILTER_SIZE / 2 : BLOCK / 2;   // (sbm_input_ctrl's)
    localparam integer MAXSH  = (MIN_DISP_MAX > -MIN_DISP_MIN) ? MIN_DISP_MAX : -MIN_DISP_MIN;   // the shift
    localparam integer LINE   = MAX_WIDTH + TAIL;
    localparam integer XW     = (LINE <= 2) ? 1 : $clog2(LINE);
    localparam integer PW     = (PREFILTER != 0) ? 7 : 8;
    localparam integer PMAX   = (PREFILTER != 0) ? 126 : 255;
    localparam integer CW     = $clog2(BLOCK * PMAX + 1);
    localparam integer SW     = $clog2(BLOCK * BLOCK * PMAX + 1);
    localparam integer TW     = $clog2(BLOCK * BLOCK * 63 + 1);
    localparam integer IW     = (NDISP <= 2) ? 1 : $clog2(NDISP);
    localparam integer LG     = SBM_LG;
    localparam integer LA     = sbm_lat_argmin(NDISP);
    localparam integer LAT_PF = sbm_lat_pf(PREFILTER, PREFILTER_SIZE);
    localparam integer PF_R   = (PREFILTER == 2) ? PREFILTER_SIZE / 2 : 0;
    localparam integer LAT_W  = LAT_PF + SBM_LAT_W;
    localparam integer LAT_C  = sbm_lat_c(INCREMENTAL, BLOCK);
    localparam integer LAT_D  = sbm_lat_d(NDISP);
    // the cost reads the right view LEAD columns ahead (sbm_cost_inc's borders): the left view, its column
    // and flags wait LEAD steps in front of it; the check (LAT_LR) follows the decision
    localparam integer LEAD   = sbm_lat_lr_lead(BORDERS, BLOCK);
    localparam integer LAT_LR = (LR_CHECK != 0) ? sbm_lat_lr(NDISP) : 0;
    localparam integer LAT_CL = LAT_C + LEAD;          // the cost as the core sees it
    localparam integer LAT_PIPE = LAT_PF + sbm_lat_pipe(INCREMENTAL, BLOCK, NDISP) + LEAD + LAT_LR;
    localparam integer FAW    = $clog2(FIFO_DEPTH);
    localparam integer WMW    = $clog2(LAT_PIPE + 2) + 1;   // the warm-up counter's width
    localparam [WMW-1:0] LAT_PIPE_WM = LAT_PIPE[WMW-1:0];
    localparam integer DESC_DEPTH = 2;           // frame descriptors between the input and output sides

    // ---- parameter checks: a configuration outside these ranges stops the elaboration with the message
    generate
        `SBM_REQUIRE(g_bad_block, BLOCK % 2 == 1 && BLOCK >= 3 && BLOCK <= 21,
                     "stereo_bm_core: BLOCK must be odd and 3 .. 21")
        `SBM_REQUIRE(g_bad_ndisp, NDISP >= 2, "stereo_bm_core: NDISP must be at least 2")
        `SBM_REQUIRE(g_bad_min_disp_max, MIN_DISP_MAX >= 0 && MIN_DISP_MAX <= 255 && NDISP + MIN_DISP_MAX <= 2048,
                     "stereo_bm_core: MIN_DISP_MAX must be 0 .. 255, and NDISP + MIN_DISP_MAX at most 2048")
        `SBM_REQUIRE(g_bad_min_disp_min, MIN_DISP_MIN <= 0 && MIN_DISP_MIN >= -255 &&
                     (MIN_DISP_MIN == 0 || (INCREMENTAL == 1 && NDISP > BLOCK / 2)),
                     "stereo_bm_core: MIN_DISP_MIN must be -255 .. 0, and below 0 needs INCREMENTAL = 1 and NDISP > BLOCK/2")
        `SBM_REQUIRE(g_bad_max_width, NDISP + BLOCK <= MAX_WIDTH,
                     "stereo_bm_core: MAX_WIDTH must be at least NDISP + BLOCK (a frame needs a valid column)")
        `SBM_REQUIRE(g_bad_dim_w, DIM_W <= 16 && MAX_WIDTH < (1 << DIM_W),
                     "stereo_bm_core: DIM_W must hold MAX_WIDTH (MAX_WIDTH < 2**DIM_W) and be at most 16")
        `SBM_REQUIRE(g_bad_nbands, NBANDS >= 1 && NBANDS <= 16 && (NBANDS & (NBANDS - 1)) == 0,
                     "stereo_bm_core: NBANDS must be a power of two, 1 .. 16")
        `SBM_REQUIRE(g_bad_prefilter, PREFILTER == 0 || PREFILTER == 1 || PREFILTER == 2,
                     "stereo_bm_core: PREFILTER must be 0 (none), 1 (xsobel) or 2 (normalized)")
        `SBM_REQUIRE(g_bad_prefilter_size, PREFILTER != 2 || (PREFILTER_SIZE % 2 == 1 && PREFILTER_SIZE >= 5 &&
                     PREFILTER_SIZE <= 21), "stereo_bm_core: PREFILTER_SIZE must be odd and 5 .. 21")
        `SBM_REQUIRE(g_bad_subpixel, SUBPIXEL == 0 || SUBPIXEL == 1, "stereo_bm_core: SUBPIXEL must be 0 or 1")
        `SBM_REQUIRE(g_bad_incremental, INCREMENTAL == 0 || INCREMENTAL == 1,
                     "stereo_bm_core: INCREMENTAL must be 0 (trees) or 1 (column sums)")
        `SBM_REQUIRE(g_bad_fifo_depth, FIFO_DEPTH >= 8 && FIFO_DEPTH <= 4096 && (FIFO_DEPTH & (FIFO_DEPTH - 1)) == 0,
                     "stereo_bm_core: FIFO_DEPTH must be a power of two, 8 .. 4096")
        `SBM_REQUIRE(g_bad_flush_wait, FLUSH_WAIT >= 1 && FLUSH_WAIT <= 255,
                     "stereo_bm_core: FLUSH_WAIT must be 1 .. 255")
        `SBM_REQUIRE(g_bad_lr_check, LR_CHECK == 0 || (LR_CHECK == 1 && INCREMENTAL == 1 && NDISP > BLOCK / 2),
                     "stereo_bm_core: LR_CHECK must be 0 or 1, and 1 needs INCREMENTAL = 1 and NDISP > BLOCK/2")
    endgenerate

    // ---- reset: synchronous, registered here once for each part of the core (the input side, the datapath
    // control, the output side), so that no reset route runs from the port, or from one register, across the
    // die; each copy is kept (Yosys merges equal flip-flops unless their always block is kept). The core
    // leaves reset one clock after rst falls; s_axis_tready is low until then. Registers that only carry
    // data (the configuration banks, the datapath) have no reset.
    reg rst_in, rst_dp, rst_out;
    (* keep *) always @(posedge clk) rst_in  <= rst;
    (* keep *) always @(posedge clk) rst_dp  <= rst;
    (* keep *) always @(posedge clk) rst_out <= rst;

    // ---- framing and steps
    wire             st_step, st_top, st_bot, st_botc, st_valid, st_init, st_sub, desc_push, desc_pop, space, push;
    wire [XW-1:0]    st_xi, st_vx;
    wire [15:0]      st_pix;
    wire [SBM_CFG_W-1:0] st_cfg_new;
    wire             st_start, st_first, st_old, st_pf_first, st_pf_last;
    wire             st_lr, st_cend, st_hold, st_trk, st_cpt, st_lcl, st_lc0, st_tail, st_tail0;
    wire [DIM_W-1:0] desc_w, desc_h;
    wire [8:0]       desc_mind;
    wire             in_busy, out_busy, obs_busy;

    // (IFW: the in-flight count holds every valid centre of the pipeline)
    sbm_input_ctrl #(
        .MAX_WIDTH(MAX_WIDTH), .XW(XW), .DIM_W(DIM_W), .NDISP(NDISP), .BLOCK(BLOCK),
        .MIN_DISP_MAX(MIN_DISP_MAX), .MIN_DISP_MIN(MIN_DISP_MIN), .FLUSH_WAIT(FLUSH_WAIT), .IFW($clog2(LAT_PIPE + 16) + 1), .DESC_DEPTH(DESC_DEPTH),
        .TOP_ROW((INCREMENTAL != 0) ? 1 : BLOCK), .PF_R(PF_R), .CFG_W(SBM_CFG_W), .LR_CHECK(LR_CHECK)
    ) u_in (
        .clk(clk), .rst(rst_in),
        .s_tdata(s_axis_tdata), .s_tvalid(s_axis_tvalid), .s_tready(s_axis_tready),
        .s_tuser(s_axis_tuser), .s_tlast(s_axis_tlast),
        .cfg_width(cfg_width), .cfg_height(cfg_height), .cfg_cap(cfg_cap),
        .cfg_tex(cfg_texture), .cfg_uniq(cfg_uniqueness), .cfg_fb(cfg_fb), .cfg_mind(cfg_min_disp),
        .cfg_lr_on(cfg_lr_on), .cfg_lr_max(cfg_lr_max),
        .space(space), .push(push), .desc_pop(desc_pop),
        .st_step(st_step), .st_xi(st_xi), .st_vx(st_vx), .st_pix(st_pix), .st_top(st_top), .st_bot(st_bot), .st_botc(st_botc),
        .st_valid(st_valid), .st_init(st_init), .st_sub(st_sub), .st_cfg_new(st_cfg_new),
        .st_start(st_start), .st_first(st_first), .st_old(st_old),
        .st_pf_first(st_pf_first), .st_pf_last(st_pf_last),
        .st_lr(st_lr), .st_cend(st_cend), .st_hold(st_hold), .st_trk(st_trk), .st_cpt(st_cpt),
        .st_lcl(st_lcl), .st_lc0(st_lc0), .st_tail(st_tail), .st_tail0(st_tail0),
        .desc_push(desc_push), .desc_w(desc_w), .desc_h(desc_h), .desc_mind(desc_mind),
        .err_clear(err_clear), .err(status_err), .busy(in_busy)
    );

    // ---- the step, registered three times: in sbm_input_ctrl (st_step, st_*: flip-flops, or one multiplexer
    // of flip-flops), here for the configuration banks (r_*), and once more for the datapath (d_*), while its
    // enable passes a two-level tree of flip-flops (below). The step data are registered in every clock
    // without an enable (the datapath reads them only when en says it is a step), so that the long routes to
    // a datapath spread over the die run from flip-flop to flip-flop.
    wire             en;         // the core's own copy of the datapath enable (below)
    reg [XW-1:0]     r_xi, d_xi, r_vx, d_vx;
    reg [15:0]       r_pix, d_pix;
    reg              r_top, r_bot, r_botc, r_valid, r_init, r_sub, r_first, r_old, r_start, r_pff, r_pfl;
    reg              d_top, d_bot, d_botc, d_valid, d_init, d_sub, d_pff, d_pfl;
    reg              r_lr, r_cend, r_hold, r_trk, r_cpt, d_lr, d_cend, d_hold, d_trk, d_cpt;
    reg              r_tail, r_tail0, d_tail, d_tail0, r_lcl, r_lc0, d_lcl, d_lc0;
    reg [SBM_CFG_W-1:0] r_cfg_new, d_cfg;
    wire [5:0]       d_cap;
    wire [15:0]      d_tex;
    wire [7:0]       d_uniq;
    wire [23:0]      d_fb;
    always @(posedge clk) begin
        r_xi <= st_xi; r_pix <= st_pix; r_top <= st_top; r_bot <= st_bot; r_botc <= st_botc;
        r_valid <= st_valid; r_init <= st_init; r_sub <= st_sub;
        r_cfg_new <= st_cfg_new; r_first <= st_first; r_old <= st_old;
        r_start <= st_start; r_pff <= st_pf_first; r_pfl <= st_pf_last; r_vx <= st_vx; d_vx <= r_vx;
        d_xi <= r_xi; d_pix <= r_pix; d_top <= r_top; d_bot <= r_bot; d_botc <= r_botc;
        d_valid <= r_valid; d_init <= r_init; d_sub <= r_sub; d_pff <= r_pff; d_pfl <= r_pfl;
        d_cfg <= r_cfg;
        r_lr <= st_lr; r_cend <= st_cend; r_hold <= st_hold; r_trk <= st_trk; r_cpt <= st_cpt;
        d_lr <= r_lr; d_cend <= r_cend; d_hold <= r_hold; d_trk <= r_trk; d_cpt <= r_cpt;
        r_tail <= st_tail; r_tail0 <= st_tail0; d_tail <= r_tail; d_tail0 <= r_tail0;
        r_lcl <= st_lcl; r_lc0 <= st_lc0; d_lcl <= r_lcl; d_lc0 <= r_lc0;
    end
    // The datapath enable, as copies of one flip-flop, each kept (Yosys would merge them): one for the core's
    // own registers and delay lines (en), one each for the window, the row history and the depth stage, for
    // the cost two per group of LG disparity lanes (stages 1-3, stages 4-5) plus one for its shared
    // registers, for the decision one per group, one more per argmin node above the groups (sbm_argmin),
    // four for the stages after the tree and one more per group for the uniqueness test (sbm_uniq), and
    // NFB, NCF and NVL for the delay lines that run beside the datapath (f*B; texture and uniqueness; the
    // valid flag).
    // A large configuration's datapath has tens of thousands of enabled flip-flops spread over the whole
    // die; one enable register driving them all would need a route far longer than the clock period.
    // The copies are the leaves of a two-level tree: st_step reaches NQ + 1 kept flip-flops, one for the
    // lanes of each of NQ ranges of lane groups (their cost and decision copies) and one for the rest, and
    // each copy is loaded from its range's flip-flop, so that no flip-flop drives copies all over the die.
    // The datapath thus sees a step two clocks after st_step, one after the banks (r_*): hence d_*.
    // The leaves' layout (which copy belongs to which module and lane group) is sbm_pipeline.vh's.
    localparam integer NG  = sbm_ng(NDISP);
    localparam integer NFB = SBM_NFB, NCF = SBM_NCF, NVL = SBM_NVL;
    localparam integer EN_COST = SBM_EN_COST, EN_DEC = sbm_en_dec(NDISP), EN_FB = sbm_en_fb(NDISP);
    localparam integer EN_CFG = sbm_en_cfg(NDISP), EN_VAL = sbm_en_val(NDISP);
    // the last leaf, the normalized prefilter's, exists only with that prefilter
    localparam integer NEN = sbm_nen(NDISP) - ((PREFILTER == 2) ? 0 : SBM_NPF);
    localparam integer NEN_COST = sbm_en_cost_n(NDISP), NEN_DEC = sbm_en_dec_n(NDISP);
    localparam integer NQ  = (NG < 4) ? NG : 4;
    // the tree's first level for enable copy i: its lane group's range, or NQ for the rest
    function integer en_range(input integer i);
        integer g;
        begin
            g = sbm_en_group(NDISP, i);
            en_range = (g < 0) ? NQ : g * NQ / NG;
        end
    endfunction
    wire [NQ:0]    en_1;
    wire [NEN-1:0] en_v;
    genvar ei;
    generate
        for (ei = 0; ei <= NQ; ei = ei + 1) begin : g_en1
            reg e;
            (* keep *) always @(posedge clk) e <= st_step && !rst_dp;
            assign en_1[ei] = e;
        end
        for (ei = 0; ei < NEN; ei = ei + 1) begin : g_en
            localparam integer R = en_range(ei);
            reg e;
            (* keep *) always @(posedge clk) e <= en_1[R];
            assign en_v[ei] = e;
        end
    endgenerate
    wire          en_win = en_v[SBM_EN_WIN], en_row = en_v[SBM_EN_ROW], en_dep = en_v[SBM_EN_DEP];
    wire [NEN_COST-1:0] en_cost = en_v[EN_COST +: NEN_COST];
    wire [NEN_DEC-1:0]  en_dec  = en_v[EN_DEC +: NEN_DEC];
    wire [NFB-1:0]  en_fb   = en_v[EN_FB +: NFB];
    wire [NCF-1:0]  en_cfg  = en_v[EN_CFG +: NCF];
    wire [NVL-1:0]  en_val  = en_v[EN_VAL +: NVL];
    assign en = en_v[SBM_EN_CORE];

    // The configuration banks of the current frame and the frame before, loaded by the datapath's own
    // start step. The load is a flip-flop (the start step registered), one copy per field (cap, texture,
    // uniqueness, f*B, minDisparity), so no logic and no single register sits in front of these enables. A step
    // reads the banks before its own load: a merged start's centre is the frame before's last row (cfg_c).
    // No reset: a frame's first step from idle (st_first) uses its new configuration and loads cfg_c; cfg_p
    // is read only by the steps of a frame merged into the one before (st_old), after two loads.
    // The step's configuration (r_cfg, a multiplexer of flip-flops) is registered into d_cfg in the clock of
    // the load, before it, one clock ahead of the datapath's enable.
    reg  [SBM_CFG_W-1:0] cfg_c, cfg_p;
    wire [SBM_CFG_W-1:0] r_cfg;
    initial begin cfg_c = {SBM_CFG_W{1'b0}}; cfg_p = {SBM_CFG_W{1'b0}}; end
    // field fi of the word: f*B, uniqueness, texture, cap, minDisparity, the left-right check (on and
    // disp12MaxDiff, side by side; its bank bits are unused and removed without LR_CHECK)
    function integer cfg_lo(input integer fi);
        cfg_lo = (fi == 0) ? SBM_CFG_FB_LO : (fi == 1) ? SBM_CFG_UNIQ_LO : (fi == 2) ? SBM_CFG_TEX_LO
               : (fi == 3) ? SBM_CFG_CAP_LO : (fi == 4) ? SBM_CFG_MIND_LO : SBM_CFG_LRON_LO;
    endfunction
    function integer cfg_fw(input integer fi);
        cfg_fw = (fi == 0) ? SBM_CFG_FB_W : (fi == 1) ? SBM_CFG_UNIQ_W : (fi == 2) ? SBM_CFG_TEX_W
               : (fi == 3) ? SBM_CFG_CAP_W : (fi == 4) ? SBM_CFG_MIND_W : SBM_CFG_LRON_W + SBM_CFG_LRMAX_W;
    endfunction
    genvar fi;
    generate
        `SBM_REQUIRE(g_bad_cfg_lr, SBM_CFG_LRMAX_LO == SBM_CFG_LRON_LO + SBM_CFG_LRON_W,
                     "stereo_bm_core: the left-right check's fields must be adjacent in the configuration word")
        for (fi = 0; fi < 6; fi = fi + 1) begin : g_cfg
            localparam integer LO = cfg_lo(fi), FW = cfg_fw(fi);
            reg ld;
            (* keep *) always @(posedge clk) ld <= st_step && !rst_dp && st_start;
            always @(posedge clk) if (ld) begin
                cfg_c[LO +: FW] <= r_cfg_new[LO +: FW]; cfg_p[LO +: FW] <= cfg_c[LO +: FW];
            end
        end
    endgenerate
    assign r_cfg = r_first ? r_cfg_new : r_old ? cfg_p : cfg_c;
    assign d_cap  = d_cfg[SBM_CFG_CAP_LO +: SBM_CFG_CAP_W];
    assign d_tex  = d_cfg[SBM_CFG_TEX_LO +: SBM_CFG_TEX_W];
    assign d_uniq = d_cfg[SBM_CFG_UNIQ_LO +: SBM_CFG_UNIQ_W];
    assign d_fb   = d_cfg[SBM_CFG_FB_LO +: SBM_CFG_FB_W];
    wire       d_lr_on  = d_cfg[SBM_CFG_LRON_LO +: SBM_CFG_LRON_W];
    wire [7:0] d_lr_max = d_cfg[SBM_CFG_LRMAX_LO +: SBM_CFG_LRMAX_W];
    /* verilator lint_off UNUSEDSIGNAL */
    wire [8:0] d_mind_unused = d_cfg[SBM_CFG_MIND_LO +: SBM_CFG_MIND_W];   // read from the bank (below)
    /* verilator lint_on UNUSEDSIGNAL */

    // minDisparity reaches the shift after the window and the depth stage from the current frame's bank
    // (cfg_c), not on delay lines beside the datapath: the datapath never holds centres of two frames with
    // different minDisparity. A frame merges into the one before only with the same minDisparity
    // (sbm_input_ctrl), and a frame that does not merge starts from idle, after the datapath has drained.
    // Two register stages on each way keep the routes flip-flop to flip-flop; a frame's value arrives three
    // clocks after its start step, before that step's column reaches the shift (SBM_LAT_WIN steps) or its
    // centre the depth stage.
    // The shift takes minD's sign and magnitude (the second register of its way).
    // (`keep`: the two ways' first registers are equal, and Yosys would merge them)
    reg [8:0] mind_w1, mind_z1, mind_d;
    reg [7:0] mind_sh;                    // |minD|
    reg       mind_neg;                   // minD < 0
    (* keep *) always @(posedge clk) begin
        mind_w1 <= cfg_c[SBM_CFG_MIND_LO +: SBM_CFG_MIND_W];
        mind_neg <= mind_w1[8]; mind_sh <= mind_w1[8] ? 8'd0 - mind_w1[7:0] : mind_w1[7:0];
    end
    (* keep *) always @(posedge clk) begin mind_z1 <= cfg_c[SBM_CFG_MIND_LO +: SBM_CFG_MIND_W]; mind_d <= mind_z1; end

    // ---- datapath: every stage advances on en
    wire [5:0] cap_w;
    sbm_delay #(.WIDTH(6), .LAT(LAT_W + LEAD)) u_dcap (.clk(clk), .en(en), .d(d_cap), .q(cap_w));

    // The window's input: the step's raw pixels and column, or (PREFILTER = 2) the normalized prefilter's
    // pixels, PF_R rows and columns back, with the datapath position's column (d_vx) delayed to match: from
    // the window on, the datapath addresses its columns by the pixels' own (the incremental cost restarts its
    // window sums at column 0 and knows which columns have no right pixel). The prefilter's cap is that of
    // the frame whose pixels it completes: the datapath's current frame (the bank, or the new word at the
    // start step, which loads the bank in this clock).
    wire [XW-1:0] w_xi, c_xi;      // the window's column, the datapath's column (for the cost's addresses)
    wire [15:0]   w_pix;
    generate
        if (PREFILTER == 2) begin : g_pf_norm
            reg [5:0] d_pfcap;
            always @(posedge clk)
                d_pfcap <= r_start ? r_cfg_new[SBM_CFG_CAP_LO +: SBM_CFG_CAP_W] : cfg_c[SBM_CFG_CAP_LO +: SBM_CFG_CAP_W];
            // the prefilter's own enable copy: it sits apart from the window (on 5e276f6 with d097b2f's
            // changes, A-norm-all's worst path ran the window's copy -> 142 tiles -> the prefilter, 8.88 ns)
            wire en_pf = en_v[sbm_en_pf(NDISP)];
            sbm_prefilter_norm #(.MAX_WIDTH(LINE), .XW(XW), .SIZE(PREFILTER_SIZE), .TAILED(BORDERS)) u_pf (
                .clk(clk), .en(en_pf), .st_xi(d_xi), .st_pix(d_pix), .st_first(d_pff), .st_last(d_pfl),
                .st_tail(d_tail), .st_tail0(d_tail0), .st_cap(d_pfcap), .q(w_pix));
            sbm_delay #(.WIDTH(XW), .LAT(LAT_PF)) u_dxpf (.clk(clk), .en(en_pf), .d(d_vx), .q(w_xi));
            assign c_xi = d_vx;
        end else begin : g_pf_in_window
            assign w_xi = d_xi;
            assign w_pix = d_pix;
            assign c_xi = d_xi;
            /* verilator lint_off UNUSEDSIGNAL */
            wire unused_pf = d_pff ^ d_pfl ^ r_start ^ (^d_vx) ^ d_tail ^ d_tail0;
            /* verilator lint_on UNUSEDSIGNAL */
        end
    endgenerate

    wire [NDISP*SW-1:0] sad;
    wire [TW-1:0]       tex;
    generate
        if (INCREMENTAL == 0) begin : g_trees
            wire [BLOCK*PW-1:0] lw, rw, lp, rp;
            sbm_window #(.MAX_WIDTH(LINE), .XW(XW), .BLOCK(BLOCK), .PREFILTER(PREFILTER), .PW(PW)) u_win (
                .clk(clk), .en(en_win), .st_xi(w_xi), .st_pix(w_pix),
                .st_top(d_top), .st_bot(d_bot), .st_botc(d_botc), .st_cend(d_cend), .st_cap(d_cap),
                .lp(lw), .rp(rw));
            sbm_mind_shift #(.WIDTH(BLOCK * PW), .MAXD(MIN_DISP_MAX)) u_shift (
                .clk(clk), .en(en_win), .neg(1'b0), .shift(mind_sh), .lcl(1'b0), .lc0(1'b0),
                .l(lw), .r(rw), .q_l(lp), .q_r(rp));
            sbm_cost #(.NDISP(NDISP), .BLOCK(BLOCK), .PW(PW), .CW(CW), .SW(SW), .TW(TW)) u_cost (
                .clk(clk), .en(en_cost[NG]), .lp(lp), .rp(rp), .cap(cap_w), .sad(sad), .tex(tex));
            /* verilator lint_off UNUSEDSIGNAL */
            // the incremental cost's inputs and its lane groups' enables
            wire unused_inc = d_init ^ d_sub ^ en_row ^ (^c_xi) ^ (^en_cost[NG-1:0]) ^ (^en_cost[2*NG:NG+1]) ^
                              d_hold ^ d_trk ^ d_cpt ^ mind_neg ^ d_lcl ^ d_lc0;
            /* verilator lint_on UNUSEDSIGNAL */
        end else begin : g_inc
            // the newest prefiltered row (a one-row window: the top flag marks row 0), the row BLOCK up
            wire [PW-1:0] lw, rw, lnew, rnew, lold, rold;
            sbm_window #(.MAX_WIDTH(LINE), .XW(XW), .BLOCK(1), .PREFILTER(PREFILTER), .PW(PW)) u_win (
                .clk(clk), .en(en_win), .st_xi(w_xi), .st_pix(w_pix),
                .st_top(d_top), .st_bot(d_bot), .st_botc(d_botc), .st_cend(d_cend), .st_cap(d_cap),
                .lp(lw), .rp(rw));
            // (the left view's clamp flags of the column the window delivers: LAT_W - 1 steps on)
            wire lcl_w, lc0_w;
            sbm_delay #(.WIDTH(2), .LAT(LAT_W - 1)) u_dlcl (
                .clk(clk), .en(en_win), .d({d_lcl, d_lc0}), .q({lcl_w, lc0_w}));
            sbm_mind_shift #(.WIDTH(PW), .MAXD(MAXSH), .NEG((MIN_DISP_MIN < 0) ? 1 : 0)) u_shift (
                .clk(clk), .en(en_win), .neg(mind_neg), .shift(mind_sh), .lcl(lcl_w), .lc0(lc0_w),
                .l(lw), .r(rw), .q_l(lnew), .q_r(rnew));
            // the column address four steps ahead of the window's output (the row history's read, through
            // its two address register levels), two steps ahead (its write, the cost's column address)
            wire [XW-1:0] xa_r, xa_pre, xa_c;
            wire          init_w, sub_w, hold_w, trk_nx, cpt_nx;
            sbm_delay #(.WIDTH(XW), .LAT(LAT_W - 4)) u_dxr (.clk(clk), .en(en_row), .d(c_xi), .q(xa_r));
            sbm_delay #(.WIDTH(XW), .LAT(2)) u_dxa (.clk(clk), .en(en_row), .d(xa_r), .q(xa_pre));
            sbm_delay #(.WIDTH(3), .LAT(LAT_W + LEAD)) u_dfl (
                .clk(clk), .en(en_row), .d({d_init, d_sub, d_hold}), .q({init_w, sub_w, hold_w}));
            sbm_rowhist #(.MAX_WIDTH(LINE), .XW(XW), .BLOCK(BLOCK), .PW(PW), .AREG(2)) u_rows (
                .clk(clk), .en(en_row), .raddr(xa_r), .waddr(xa_pre), .lnew(lnew), .rnew(rnew),
                .lold(lold), .rold(rold));
            // With the left-right check the cost reads the right view LEAD columns ahead of the left: the
            // left view, its column address and flags wait LEAD steps (the row history keeps the columns
            // together), and past the frame's width the left view holds its column W - 1 (hold_w), as
            // OpenCV's clamped window reads it; the right view's flags come one step ahead (sbm_cost_inc).
            wire [PW-1:0] lnew_c, lold_c;
            if (BORDERS != 0) begin : g_lead
                wire [PW-1:0] lnew_l, lold_l;
                reg  [PW-1:0] ln_h, lo_h;        // the last column inside the frame
                sbm_delay #(.WIDTH(2 * PW), .LAT(LEAD)) u_dleft (
                    .clk(clk), .en(en_row), .d({lnew, lold}), .q({lnew_l, lold_l}));
                sbm_delay #(.WIDTH(XW), .LAT(LEAD)) u_dxc (.clk(clk), .en(en_row), .d(xa_pre), .q(xa_c));
                sbm_delay #(.WIDTH(2), .LAT(LAT_W + LEAD - 1)) u_dfr (
                    .clk(clk), .en(en_row), .d({d_trk, d_cpt}), .q({trk_nx, cpt_nx}));
                assign lnew_c = hold_w ? ln_h : lnew_l;
                assign lold_c = hold_w ? lo_h : lold_l;
                always @(posedge clk) if (en_row) begin ln_h <= lnew_c; lo_h <= lold_c; end
            end else begin : g_no_lead
                assign lnew_c = lnew; assign lold_c = lold; assign xa_c = xa_pre;
                assign trk_nx = 1'b0; assign cpt_nx = 1'b0;
                /* verilator lint_off UNUSEDSIGNAL */
                wire unused_lead = hold_w ^ d_trk ^ d_cpt;
                /* verilator lint_on UNUSEDSIGNAL */
            end
            sbm_cost_inc #(.MAX_WIDTH(LINE), .XW(XW), .NDISP(NDISP), .BLOCK(BLOCK), .PW(PW),
                           .CW(CW), .SW(SW), .TW(TW), .LG(LG), .BR((BORDERS != 0) ? BLOCK / 2 : 0)) u_cost (
                .clk(clk), .en(en_cost), .xe_in(xa_c), .init_in(init_w), .sub_in(sub_w),
                .lnew_in(lnew_c), .rnew_in(rnew), .lold_in(lold_c), .rold_in(rold), .cap_in(cap_w),
                .trk_nx_in(trk_nx), .cpt_nx_in(cpt_nx), .sad(sad), .tex(tex));
        end
    endgenerate

    wire [15:0] tex_c;
    wire [7:0]  uniq_c;
    // the texture and uniqueness thresholds to the decision's D1 (sbm_decide: LA + 2 steps after the SADs)
    sbm_delay #(.WIDTH(24), .LAT(LAT_W + LAT_CL + LA + 2), .NEN(NCF)) u_dcfg (
        .clk(clk), .en(en_cfg), .d({d_tex, d_uniq}), .q({tex_c, uniq_c}));
    // f*B to the depth stage, LAT_W + LAT_CL + LAT_D (+ LAT_LR) steps on NFB enable copies (the line runs
    // from the input side to the depth stage, 24 bits wide and about 35 stages long on B)
    wire [23:0] fb_d;
    sbm_delay #(.WIDTH(24), .LAT(LAT_W + LAT_CL + LAT_D + LAT_LR), .NEN(NFB)) u_dfb (
        .clk(clk), .en(en_fb), .d(d_fb), .q(fb_d));

    wire [15:0] disp_dec, cost_dec, disp;
    wire        disp_dec_ok;
    sbm_decide #(.NDISP(NDISP), .SW(SW), .TW(TW), .IW(IW), .PREFILTER(PREFILTER), .SUBPIXEL(SUBPIXEL),
                 .LG(LG)) u_dec (
        .clk(clk), .en(en_dec), .sad(sad), .tex(tex), .cfg_tex(tex_c), .cfg_uniq(uniq_c), .disp(disp_dec),
        .disp_ok(disp_dec_ok), .cost(cost_dec));

    // ---- the left-right check (LR_CHECK = 1) on the decided centres, before minDisparity's offset: the
    // centres of the check's columns (st_lr) with a valid disparity take part, with their frame's setting
    generate
        if (LR_CHECK != 0) begin : g_lr
            wire       lr_part, lr_on;
            wire [7:0] lr_max;
            sbm_delay #(.WIDTH(10), .LAT(LAT_W + LAT_CL + LAT_D), .NEN(NCF)) u_dlr (
                .clk(clk), .en(en_cfg), .d({d_lr, d_lr_on, d_lr_max}), .q({lr_part, lr_on, lr_max}));
            sbm_lr_check #(.NDISP(NDISP), .IW(IW)) u_lr (
                .clk(clk), .en(en_v[sbm_en_lr(NDISP)]), .in_ok(lr_part && disp_dec_ok),
                .in_disp(disp_dec), .in_cost(cost_dec), .in_on(lr_on), .in_lim(lr_max), .disp(disp));
        end else begin : g_no_lr
            assign disp = disp_dec;
            /* verilator lint_off UNUSEDSIGNAL */
            wire unused_lr = d_lr ^ d_lr_on ^ (^d_lr_max) ^ (^cost_dec) ^ disp_dec_ok ^ en_v[sbm_en_lr(NDISP)];
            /* verilator lint_on UNUSEDSIGNAL */
        end
    endgenerate

    wire [31:0] result;
    sbm_depth u_depth (.clk(clk), .en(en_dep), .disp(disp), .mind(mind_d), .fb(fb_d), .result(result));

    wire valid_out;
    sbm_delay #(.WIDTH(1), .LAT(LAT_PIPE), .NEN(NVL)) u_dvalid (
        .clk(clk), .en(en_val), .d(d_valid), .q(valid_out));

    // valid_out must not be X after reset (Icarus): the delay line is cleared by running it. The push into
    // the result FIFO is registered twice with its data (the pipeline's end and the FIFO may sit far apart:
    // on 60ee1c4, A-norm-all's worst path ran one push register -> 87 tiles -> the FIFO's full
    // flag, 7.53 ns). The input side counts the first register's push (push_r).
    reg [WMW-1:0] warm;
    reg        warm_ok, push_r, push_f;
    reg [31:0] result_r, result_f;
    always @(posedge clk) begin
        if (rst_dp) begin
            warm <= 0; warm_ok <= 1'b0; push_r <= 1'b0; push_f <= 1'b0;
        end else begin
            if (en && !warm_ok) warm <= warm + 1'b1;
            warm_ok <= warm_ok || (warm > LAT_PIPE_WM);
            push_r  <= en && valid_out && warm_ok;
            push_f  <= push_r;
        end
        result_r <= result;
        result_f <= result_r;
    end
    assign push = push_r;

    // ---- results and the output raster
    wire [31:0]   res_data;
    wire          res_empty, res_full, res_pop;
    wire [FAW:0]  res_count;
`ifdef SYNTHESIS
    /* verilator lint_off UNUSEDSIGNAL */
    wire          res_full_unused = res_full;   // the step reserve (space) replaces full
    /* verilator lint_on UNUSEDSIGNAL */
`else
    // The step reserve (space, below) must keep the FIFO from filling up: a result pushed into a full FIFO
    // would be lost. The simulation stops on it.
    always @(posedge clk)
        if (!rst_out && push_f && res_full)
            $fatal(1, "stereo_bm_core: a result was pushed into the full result FIFO (the step reserve is short)");
`endif
    sbm_fifo #(.WIDTH(32), .DEPTH(FIFO_DEPTH), .AW(FAW)) u_res (
        .clk(clk), .rst(rst_out),
        .wr_en(push_f), .wr_data(result_f),
        .rd_en(res_pop), .rd_data(res_data),
        .empty(res_empty), .full(res_full), .count(res_count));
    // A step's enable reaches the datapath three clocks later (st_step, the tree's two levels), its result
    // (at most one per step) is pushed two clocks after that, and `space` sees the count one clock late: six
    // entries in reserve for the steps not yet counted (the count grows by <= 1 a clock).
    localparam integer SPACE_I = FIFO_DEPTH - 6;
    localparam [FAW:0] SPACE_LIMIT = SPACE_I[FAW:0];
    reg space_r;
    always @(posedge clk) space_r <= !rst_out && (res_count < SPACE_LIMIT);
    assign space = space_r;

    wire [31:0] o_tdata;
    wire        o_tvalid, o_tready, o_tuser, o_tlast, o_teof;
    // a frame's valid columns [X0, X1) = [max(0, maxD) + R, W - max(R, -minD)) and invalid word:
    // {depth 0, disparity (minD - 1) * 16} (a first column past MAX_WIDTH, of a frame with no valid column,
    // saturates; X1 below 0 is 0)
    localparam integer X0_I = NDISP - 1 + BLOCK / 2;
    localparam integer R_I  = BLOCK / 2;
    localparam signed [DIM_W+9:0] X0_E = X0_I[DIM_W+9:0], R_X = R_I[DIM_W+9:0], MAXW_E = MAX_WIDTH[DIM_W+9:0];
    // The descriptor reaches the obstacle stage a clock after the input side's start decision, registered
    // (dsc_*), so that the decision drives no write enable of its FIFO across the die. The obstacle stage
    // writes its settings register (sbm_obstacles' q_side) into its FIFO at that push, a clock after the
    // start decision: with the two registers here (ob_1, ob_2) it takes them as they were two clocks before
    // the start was accepted, as the frame's other settings (sbm_input_ctrl). The output side takes the
    // descriptor a clock later again (dsc2_*): its valid
    // columns and invalid word are two register stages from minDisparity (an adder or a compare each; the
    // input side counts the descriptors it pushes, so a later push cannot overfill the output's FIFO).
    reg              dsc_push, dsc2_push;
    reg [DIM_W-1:0]  dsc_w, dsc_h, dsc2_w, dsc2_h, dsc2_x0, dsc2_x1;
    reg signed [DIM_W+9:0] dsc_x0s, dsc_x1d;       // maxD + R; -max(R, -minD)
    reg [15:0]       dsc_inv, dsc2_inv;            // (minD - 1) * 16
    wire signed [DIM_W+9:0] mind_e = {{(DIM_W+1){desc_mind[8]}}, desc_mind};
    wire signed [DIM_W+9:0] x1_sum = {10'd0, dsc_w} + dsc_x1d;
    always @(posedge clk) begin
        dsc_push <= desc_push && !rst_in;
        dsc_w <= desc_w; dsc_h <= desc_h;
        dsc_x0s <= X0_E + mind_e;
        dsc_x1d <= (mind_e < -R_X) ? mind_e : -R_X;
        dsc_inv <= {{3{desc_mind[8]}}, desc_mind, 4'd0} - 16'd16;
        dsc2_push <= dsc_push && !rst_in;
        dsc2_w <= dsc_w; dsc2_h <= dsc_h; dsc2_inv <= dsc_inv;
        dsc2_x0 <= (dsc_x0s > MAXW_E) ? {DIM_W{1'b1}} : (dsc_x0s < R_X) ? R_X[DIM_W-1:0] : dsc_x0s[DIM_W-1:0];
        dsc2_x1 <= (x1_sum < 0) ? {DIM_W{1'b0}} : x1_sum[DIM_W-1:0];
    end
    sbm_output #(.DIM_W(DIM_W), .BLOCK(BLOCK), .DW(32), .DESC_DEPTH(DESC_DEPTH)) u_out (
        .clk(clk), .rst(rst_out),
        .desc_push(dsc2_push), .desc_w(dsc2_w), .desc_h(dsc2_h), .desc_x0(dsc2_x0), .desc_x1(dsc2_x1),
        .desc_inv({16'd0, dsc2_inv}), .desc_pop(desc_pop),
        .res_data(res_data), .res_empty(res_empty), .res_pop(res_pop),
        .m_tdata(o_tdata), .m_tvalid(o_tvalid), .m_tready(o_tready),
        .m_tuser(o_tuser), .m_tlast(o_tlast), .m_teof(o_teof), .busy(out_busy));

    // ---- obstacles: the too-close flag on the pixels, the band and frame records (their settings are
    // sampled with the frame's own: registered here, taken at the registered descriptor push, dsc_push)
    localparam integer OBW = 7 * DIM_W + 16 + 24;
    wire [OBW-1:0]  ob_in = {cfg_width, cfg_roi_x0, cfg_roi_y0, cfg_roi_x1, cfg_roi_y1, cfg_query_x, cfg_query_y,
                             cfg_near, cfg_min_pixels};
    reg  [OBW-1:0]  ob_1, ob_2;
    // (kept: ob_1 and ob_2 equal the input controller's own registers of cfg_width, which are kept too, so that
    // Yosys does not merge them into one flip-flop for both sides of the die)
    (* keep *) always @(posedge clk) begin ob_1 <= ob_in; ob_2 <= ob_1; end
    wire [DIM_W-1:0] ob_width, ob_roi_x0, ob_roi_y0, ob_roi_x1, ob_roi_y1, ob_query_x, ob_query_y;
    wire [15:0]      ob_near;
    wire [23:0]      ob_min_pixels;
    assign {ob_width, ob_roi_x0, ob_roi_y0, ob_roi_x1, ob_roi_y1, ob_query_x, ob_query_y, ob_near,
            ob_min_pixels} = ob_2;
    sbm_obstacles #(.DIM_W(DIM_W), .NBANDS(NBANDS), .DW(32)) u_obs (
        .clk(clk), .rst(rst_out),
        .cfg_width(ob_width), .cfg_near(ob_near), .cfg_min_pixels(ob_min_pixels),
        .cfg_roi_x0(ob_roi_x0), .cfg_roi_y0(ob_roi_y0), .cfg_roi_x1(ob_roi_x1), .cfg_roi_y1(ob_roi_y1),
        .cfg_query_x(ob_query_x), .cfg_query_y(ob_query_y), .frame_push(dsc_push),
        .s_tdata(o_tdata), .s_tvalid(o_tvalid), .s_tready(o_tready), .s_tuser(o_tuser), .s_tlast(o_tlast),
        .s_teof(o_teof),
        .m_tdata(m_axis_tdata), .m_tvalid(m_axis_tvalid), .m_tready(m_axis_tready), .m_tuser(m_axis_tuser),
        .m_tlast(m_axis_tlast), .m_teof(m_axis_teof), .m_tnear(m_axis_tnear),
        .r_tdata(m_rec_tdata), .r_tvalid(m_rec_tvalid), .r_tready(m_rec_tready), .r_tlast(m_rec_tlast),
        .rec_drop(rec_drop), .busy(obs_busy));

    // busy is registered (one clock after the state it reports), so that whatever the status output drives
    // pulls on no register of the step decision (`drained`, the input state)
    reg busy_r;
    always @(posedge clk) busy_r <= !rst_dp && (in_busy || out_busy || obs_busy);
    assign busy = busy_r;
endmodule
`default_nettype wire
