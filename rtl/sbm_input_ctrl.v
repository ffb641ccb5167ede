// sbm_input_ctrl: AXI4-Stream video input, framing and the step sequence that drives the datapath.
//
// A "step" is one raster position (xi, yi) of the current frame: an accepted pixel, or a padding / flush
// position generated internally. Every pipeline stage of the datapath advances on a step (step = enable),
// so the datapath is a pure function of the step sequence. For each step this block also says which
// centre pixel the step completes (st_valid: a pixel inside OpenCV's valid region), whose frame's
// configuration the centre uses (st_start, st_first, st_old, st_cfg_new: the core keeps the banks), and the
// vertical border flags of the prefilter.
//
// Frame geometry: the step at (xi, yi) completes centre (xi - LAG, yi - LAG), LAG = BLOCK/2 + 1, wrapping
// to the previous row for xi < LAG. The last rows of a frame therefore need one more row of steps: after
// the last pixel the block waits up to FLUSH_WAIT cycles for the next start of frame; if it comes and has
// the same width and minDisparity, the new frame's first row doubles as the old frame's flush row (no stall
// between back-to-back frames); otherwise it runs the flush row itself (input held) and drains the pipeline.
// Columns here are the datapath's: the left view's column x is datapath column p = x + m, m = max(0, -minD)
// (sbm_mind_shift delays the left view by m for a negative minDisparity minD). OpenCV's valid columns
// [max(0, maxD) + r, min(W - r, W + minD)), maxD = minD + NDISP - 1, r = BLOCK/2, are datapath columns
// [max(0, maxD) + r + m, min(W - r + m, W)).
// With the border datapath (the left-right check, LR_CHECK = 1, or a negative minDisparity, MIN_DISP_MIN < 0)
// a row is W + TAIL positions, TAIL = BLOCK/2: the positions past the width take no input (padding steps)
// and complete the border centres up to datapath column W - 1 (the check reads them; with a negative minD the
// valid ones reach it); position W completes column W - r - 1, and position 0 column W - 1 of the row before.
//
// Framing faults (each sets a sticky bit of err, cleared by err_clear or reset):
//   err[0] cfg     configuration out of range at start of frame (width not in BLOCK+1..MAX_WIDTH, height
//                  < BLOCK+1, cap = 0, minDisparity outside MIN_DISP_MIN .. MIN_DISP_MAX, the left-right
//                  check on in a build without it): the frame is consumed and dropped, no output frame
//   err[1] short   tlast before the configured width: the rest of the line is padded with zero pixels
//   err[2] long    no tlast at the configured width: pixels are dropped up to and including the next tlast
//                  (on a frame's last line too, after the frame has flushed and the block is idle)
//   err[3] sof     start of frame inside a frame: the frame is completed with zero pixels, then the new
//                  frame starts with that beat
//   err[4] orphan  a pixel outside any frame (before a start of frame): dropped
// Every started frame therefore produces exactly width x height output pixels.
`default_nettype none
module sbm_input_ctrl #(
    parameter integer MAX_WIDTH  = 640,
    parameter integer XW         = 10,
    parameter integer DIM_W      = 12,
    parameter integer NDISP      = 64,
    parameter integer BLOCK      = 9,
    parameter integer MIN_DISP_MAX = 0,   // the largest minDisparity a frame may ask for, 0 .. 255
    parameter integer MIN_DISP_MIN = 0,   // the smallest, -255 .. 0 (below 0: the border datapath's steps)
    parameter integer FLUSH_WAIT = 16,
    parameter integer IFW        = 8,
    parameter integer DESC_DEPTH = 2,        // entries of the output side's descriptor FIFO
    parameter integer TOP_ROW    = BLOCK,  // st_top when the step's row is this (the prefiltered top row is 0)
    parameter integer PF_R       = 0,      // the prefilter's look-ahead in rows and columns beyond the window's
                                           // (sbm_prefilter_norm: PREFILTER_SIZE / 2; 0 for xsobel and none)
    parameter integer CFG_W      = 72,     // the configuration word's width: sbm_pipeline.vh's SBM_CFG_W
    parameter integer LR_CHECK   = 0       // 1: the left-right check is built in: every row runs BLOCK/2 more
                                           // steps past its width (the border centres the check reads), as
                                           // with MIN_DISP_MIN < 0; 0: a frame asking for the check is a
                                           // configuration fault
) (
    input  wire             clk,
    input  wire             rst,
    // AXI4-Stream video in
    input  wire [15:0]      s_tdata,
    input  wire             s_tvalid,
    output reg              s_tready,
    input  wire             s_tuser,
    input  wire             s_tlast,
    // run-time configuration, sampled at start of frame
    input  wire [DIM_W-1:0] cfg_width,
    input  wire [DIM_W-1:0] cfg_height,
    input  wire [5:0]       cfg_cap,
    input  wire [15:0]      cfg_tex,
    input  wire [7:0]       cfg_uniq,
    input  wire [23:0]      cfg_fb,
    input  wire [8:0]       cfg_mind,   // minDisparity (two's complement), MIN_DISP_MIN .. MIN_DISP_MAX
    input  wire             cfg_lr_on,  // the left-right check (LR_CHECK = 1 builds only)
    input  wire [7:0]       cfg_lr_max, // its disp12MaxDiff
    // flow control from the back end
    input  wire             space,      // result FIFO not full
    input  wire             push,       // a valid centre's result left the pipeline
    input  wire             desc_pop,   // the output side took a descriptor from its FIFO
    // the step, registered one clock after its decision: st_* are valid with st_step (each is a flip-flop
    // or one multiplexer of flip-flops, so the decision logic drives no long routes to the datapath)
    output reg              st_step,
    output wire [XW-1:0]    st_xi,      // the step's input column
    output wire [XW-1:0]    st_vx,      // the column of the datapath's position (st_xi when PF_R = 0)
    output wire [15:0]      st_pix,
    output wire             st_top,
    output wire             st_bot,
    output wire             st_botc,
    output wire             st_valid,
    output wire             st_init,    // the step's column starts a frame's column sums (incremental cost)
    output wire             st_sub,     // the step's column sums drop the row BLOCK rows up (incremental)
    output wire [CFG_W-1:0] st_cfg_new, // the configuration word (sbm_pipeline.vh SBM_CFG_*) sampled for a
                                        // frame that starts at this step
    output wire             st_start,   // the step starts a frame (from idle or merged)
    output wire             st_first,   // the step starts a frame from idle
    output wire             st_old,     // the step's centre belongs to the frame before (merged frames)
    output wire             st_pf_first, // the step's raw row is a frame's row 0 (sbm_prefilter_norm)
    output wire             st_pf_last,  // the step's raw row is a frame's last row
    // The border datapath (TAIL > 0): the step's centre takes part in the left-right check (datapath
    // columns [max(maxD + 1, 0) + m, W) of a valid row); the step's column (c = xi - 1, or W + TAIL - 1 at
    // xi = 0) is column W - 1 (st_cend: xsobel's constant column), lies past the frame for the left view
    // (st_hold: c - m >= W, the cost holds the left view's column W - 1), makes the cost's right view
    // follow the row (st_trk: maxD' < c < W + minD', minD' = max(minD, 0), maxD' = minD' + NDISP - 1) or
    // capture the columns of the left border (st_cpt: c = maxD' - BLOCK/2 + 1); all 0 without a tail.
    // The datapath column lies left of the left view (st_lcl: c < m, sbm_mind_shift takes the left view's
    // column 0 for it), or is column 0 (st_lc0).
    output wire             st_lr,
    output wire             st_cend,
    output wire             st_hold,
    output wire             st_trk,
    output wire             st_cpt,
    output wire             st_lcl,
    output wire             st_lc0,
    output wire             st_tail,    // the step's input position is past its row's width (sbm_prefilter_norm)
    output wire             st_tail0,   // the first such position (column W)
    // frame descriptor for the output side
    output wire             desc_push,
    output wire [DIM_W-1:0] desc_w,
    output wire [DIM_W-1:0] desc_h,
    output wire [8:0]       desc_mind,
    // status
    input  wire             err_clear,
    output reg  [4:0]       err,
    output wire             busy
);
`include "sbm_pipeline.vh"
    generate
        `SBM_REQUIRE(g_bad_cfg_w, CFG_W == SBM_CFG_W, "sbm_input_ctrl: CFG_W must be sbm_pipeline.vh's SBM_CFG_W")
    endgenerate
    localparam integer R   = BLOCK / 2;
    // steps per row past the frame's width: BLOCK/2 for the border centres, and at least the prefilter's
    // look-ahead (its window's columns past W - 1 are those steps')
    localparam integer BORDERS = (LR_CHECK != 0 || MIN_DISP_MIN < 0) ? 1 : 0;
    localparam integer TAIL = (BORDERS == 0) ? 0 : (PF_R > R) ? PF_R : R;
    localparam integer LAG = R + 1;
    localparam integer X0  = NDISP - 1 + R;
    localparam integer YW  = DIM_W + 1;     // extended rows up to H + 2
    localparam integer CWD = DIM_W + 3;     // comparison width
    localparam integer LXW = ((DIM_W > 8) ? DIM_W : 8) + 2;    // the minDisparity-dependent column bounds

    localparam integer MIN_DIM_I = (BLOCK + 1 > 2 * PF_R + 1) ? BLOCK + 1 : 2 * PF_R + 1;
    localparam integer LAGX0_I   = LAG + X0;
    localparam integer LAGR_I    = LAG + R;
    localparam [DIM_W-1:0] MIN_DIM  = MIN_DIM_I[DIM_W-1:0];
    localparam [DIM_W-1:0] MAX_W    = MAX_WIDTH[DIM_W-1:0];
    localparam [7:0]       WAIT_MAX = FLUSH_WAIT[7:0];
    localparam [LXW-1:0]   L_LAGX0  = LAGX0_I[LXW-1:0];
    localparam integer TAIL_M1_I = TAIL - 1;
    localparam integer NDISP1_I  = NDISP + 1;
    localparam [XW-1:0]    X_TAIL_M1 = TAIL_M1_I[XW-1:0];   // (all ones without a tail: fw - 1)
    localparam [LXW-1:0]   L_R      = R[LXW-1:0];
    localparam [LXW-1:0]   L_NDISP1 = NDISP1_I[LXW-1:0];
    localparam [7:0]       TAIL8    = TAIL[7:0];
    localparam [7:0]       R8       = R[7:0];
    localparam [LXW-1:0]   L_LAGR   = LAGR_I[LXW-1:0];
    localparam [LXW-1:0]   L_ONE    = 1;
    localparam [LXW-1:0]   L_TAILR  = (TAIL == 0) ? {LXW{1'b0}} : R[LXW-1:0];
    localparam [CWD-1:0]   C_LAGR   = LAGR_I[CWD-1:0];
    localparam [CWD-1:0]   C_TOP    = TOP_ROW[CWD-1:0];
    localparam integer TOP_M1_I   = TOP_ROW - 1;
    localparam [YW-1:0]    Y_LAGR   = LAGR_I[YW-1:0];
    localparam [YW-1:0]    Y_TOP    = TOP_ROW[YW-1:0];
    localparam [YW-1:0]    Y_TOP_M1 = TOP_M1_I[YW-1:0];
    localparam integer BLOCK1_I = BLOCK + 1;
    localparam [YW-1:0]    Y_BLOCK  = BLOCK[YW-1:0];
    localparam [YW-1:0]    Y_BLOCK1 = BLOCK1_I[YW-1:0];

    localparam [2:0] S_IDLE = 3'd0, S_RUN = 3'd1, S_PADL = 3'd2, S_PADF = 3'd3,
                     S_END = 3'd4, S_FLUSH = 3'd5, S_DROP = 3'd6;

    reg [2:0]       state;
    reg [XW-1:0]    xi;
    reg [YW-1:0]    yi;
    reg [DIM_W-1:0] fw, fh;
    reg [8:0]       fmind;              // the frame's minDisparity
    reg [7:0]       fmneg;              // its m = max(0, -minD)
    reg [LXW-1:0]   vhi;                // the valid centres' positions are below vhi + 1 (W + min(m, R))
    reg [LXW-1:0]   hold_lim;           // the left view lies past the frame beyond position W + m
    reg             hold0;              // and at position 0 (column W + TAIL - 1: m < TAIL)
    reg [XW-1:0]    fws_m1;             // the row's last position: fw + TAIL - 1
    reg             tail;               // the position is past the frame's width (TAIL > 0)
    reg [LXW-1:0]   lagl;               // vx >= lagl: the next position's centre takes part in the check
    reg             fw_lr_ok;           // column W - 1 takes part (W >= maxD + 2)
    reg [LXW-1:0]   c_trk_lo, c_trk_hi, c_cpt;   // the cost's column flags as positions (st_trk, st_cpt)
    reg             c_trk0;             // st_trk at position 0 (column W + TAIL - 1: minD >= TAIL)
    reg [LXW-1:0]   lagx_m1;            // its first valid centre's column + LAG - 1 (the column compare)
    reg             fh_prev_odd;        // the height of the frame before is odd
    reg             merged, discard, tail_done;
    reg [7:0]       timer;
    reg             timed_out;          // timer >= FLUSH_WAIT (registered with the timer)
    reg [IFW-1:0]   inflight;           // valid centres stepped but not yet pushed into the result FIFO
    reg             drained;            // inflight == 0 (registered with it: off the step path)
    reg             inc;                // a valid centre stepped last clock (registered: off the step path)

    // The configuration is registered twice in every clock: first beside its inputs, with each field's range
    // check and the adders of the frame's bounds (c_*), then beside the start decision, with the AND of the
    // checks and the width compare of a merge (q_*). A start-of-frame beat waits two clocks (sof_wait,
    // sof_pend) so that these registers describe it. The frame therefore uses cfg_* as they were two clocks
    // before its first beat is accepted, and the start decision depends on registers only, each a short
    // route from its loads (two idle clocks per frame).
    reg [DIM_W-1:0] q_width, q_height;
    reg [5:0]       q_cap;
    reg [15:0]      q_tex;
    reg [7:0]       q_uniq;
    reg [23:0]      q_fb;
    reg [8:0]       q_mind;
    // minDisparity's bounds of the columns, each from cfg_min_disp by one adder (the frame's own pick among
    // them needs no adder): minD >= 0 (_p) and minD < 0 with m = -minD large (_n)
    reg [7:0]       q_mpos, q_mneg;     // max(minD, 0), max(-minD, 0)
    reg             q_neg;              // minD < 0
    reg             q_n_nd1, q_n_nd, q_n_r;   // m >= NDISP - 1, m >= NDISP, m >= R
    reg [LXW-1:0]   q_lagx0_p, q_lagx0_n;     // LAG + R + NDISP - 1 + minD, LAG + R + m
    reg [LXW-1:0]   q_lrlo1_p, q_lrlo1_n;     // NDISP + 1 + minD, m + 1
    reg [LXW-1:0]   q_wt;               // the width + R with a tail (the wrap rule's compare)
    reg [7:0]       q_vadd;             // min(m, R)
    reg             q_same_w, sof_pend;
    reg             q_ok;               // the range check: the AND of the fields' checks (c_*_ok)
    reg             q_lr_on;
    reg [7:0]       q_lr_max;
    // the first stage: each setting registered beside its input, with its own range check and the adders
    // of the frame's bounds
    reg [DIM_W-1:0] c_width, c_height;
    reg [5:0]       c_cap;
    reg [15:0]      c_tex;
    reg [7:0]       c_uniq;
    reg [23:0]      c_fb;
    reg [8:0]       c_mind;
    reg [7:0]       c_mpos, c_mneg;
    reg             c_neg;
    reg             c_n_nd1, c_n_nd, c_n_r;
    reg [LXW-1:0]   c_lagx0_p, c_lagx0_n;
    reg [LXW-1:0]   c_lrlo1_p, c_lrlo1_n;
    reg [LXW-1:0]   c_wt;
    reg [7:0]       c_vadd;
    // the range check, one register per field (each next to its own configuration input: the fields come
    // from registers spread over the die, and one compare of all of them had the longest route of A-norm)
    reg             c_w_ok, c_h_ok, c_cap_ok, c_mind_ok, c_lr_ok;
    reg             c_lr_on;
    reg [7:0]       c_lr_max;
    reg             sof_wait;
    // cfg_min_disp within the build's range (a signed compare with each bound)
    // (each bound below -255 is -256: no frame's minDisparity reaches it)
    localparam integer MDMAX_I = MIN_DISP_MAX, MDMIN_I = MIN_DISP_MIN;
    localparam integer N_ND1_I = (NDISP - 1 > 256) ? -256 : 1 - NDISP, N_ND_I = (NDISP > 256) ? -256 : -NDISP;
    localparam integer N_R_I = -R;
    localparam signed [9:0] MDMAX = MDMAX_I[9:0], MDMIN = MDMIN_I[9:0];
    localparam signed [9:0] N_ND1 = N_ND1_I[9:0], N_ND = N_ND_I[9:0], N_R = N_R_I[9:0];
    wire signed [9:0] mind_s = {cfg_mind[8], cfg_mind};
    wire            mind_ok = (mind_s <= MDMAX) && (mind_s >= MDMIN);
    wire [7:0]      mneg_c = 8'd0 - cfg_mind[7:0];
    wire [LXW-1:0]  mind_x = {{(LXW-9){cfg_mind[8]}}, cfg_mind};     // sign-extended
    (* keep *) always @(posedge clk) begin
        c_height <= cfg_height; c_cap <= cfg_cap; c_tex <= cfg_tex;
        c_uniq <= cfg_uniq; c_fb <= cfg_fb; c_mind <= cfg_mind;
        c_neg <= cfg_mind[8];
        c_mpos <= cfg_mind[8] ? 8'd0 : cfg_mind[7:0];
        c_mneg <= cfg_mind[8] ? mneg_c : 8'd0;
        c_n_nd1 <= (mind_s <= N_ND1); c_n_nd <= (mind_s <= N_ND); c_n_r <= (mind_s <= N_R);
        c_lagx0_p <= L_LAGX0 + mind_x;
        c_lagx0_n <= L_LAGR - mind_x;
        c_lrlo1_p <= L_NDISP1 + mind_x;
        c_lrlo1_n <= L_ONE - mind_x;
        c_wt <= {{(LXW-DIM_W){1'b0}}, cfg_width} + L_TAILR;
        c_vadd <= !cfg_mind[8] ? 8'd0 : (mind_s <= N_R) ? R8 : mneg_c;
        c_w_ok <= (cfg_width >= MIN_DIM) && (cfg_width <= MAX_W);
        c_h_ok <= (cfg_height >= MIN_DIM);
        c_cap_ok <= (cfg_cap != 6'd0);
        c_mind_ok <= mind_ok;
        c_lr_ok <= (LR_CHECK != 0) || !cfg_lr_on;
        c_lr_on <= cfg_lr_on; c_lr_max <= cfg_lr_max;
        sof_wait <= !rst && s_tvalid && s_tuser && !s_tready;
    end
    // Both stages are kept, bit for bit: the core's obstacle settings register cfg_width twice too (ob_1,
    // ob_2), and Yosys merged those flip-flops with this block's equal ones (the width, and the low bits of
    // c_wt, which adding R leaves alone), so that the obstacle stage's band-edge adders and this block's
    // width arithmetic shared registers and logic across the die (A-all's worst path on 9a5ce89: q_width ->
    // 67 tiles -> an edge adder -> 30 tiles -> fw_m1)
    (* keep *) always @(posedge clk) c_width <= cfg_width;
    (* keep *) always @(posedge clk) q_width <= c_width;
    // the second stage: what the start decision and a frame's start read
    (* keep *) always @(posedge clk) begin
        q_cap <= c_cap;
        q_fb <= c_fb;
        q_height <= c_height;
        q_lagx0_n <= c_lagx0_n;
        q_lagx0_p <= c_lagx0_p;
        q_lr_max <= c_lr_max;
        q_lr_on <= c_lr_on;
        q_lrlo1_n <= c_lrlo1_n;
        q_lrlo1_p <= c_lrlo1_p;
        q_mind <= c_mind;
        q_mneg <= c_mneg;
        q_mpos <= c_mpos;
        q_n_nd <= c_n_nd;
        q_n_nd1 <= c_n_nd1;
        q_n_r <= c_n_r;
        q_neg <= c_neg;
        q_tex <= c_tex;
        q_uniq <= c_uniq;
        q_vadd <= c_vadd;
        q_wt <= c_wt;
        q_ok <= c_w_ok && c_h_ok && c_cap_ok && c_mind_ok && c_lr_ok;
        q_same_w <= (c_width == fw) && (c_mind == fmind);
        sof_pend <= !rst && sof_wait && s_tvalid && s_tuser && !s_tready;
    end
    // the frame's bounds as positions, picked by minD's sign and size (each a multiplexer of registers and
    // constants, or one adder behind it): the first position that completes a valid centre (q_lagx0 =
    // LAG + max(0, maxD) + r + m), the check's (q_lagl + 1 = LAG + max(maxD + 1, 0) + m) and its first
    // column + 1 (q_lrlo1)
    wire [LXW-1:0] q_lagx0 = !q_neg ? q_lagx0_p : q_n_nd1 ? q_lagx0_n : L_LAGX0;
    wire [LXW-1:0] q_lagl  = !q_neg ? q_lagx0_p - L_R : q_n_nd ? q_lagx0_n - L_R - 1'b1 : L_LAGX0 - L_R;
    wire [LXW-1:0] q_lrlo1 = !q_neg ? q_lrlo1_p : q_n_nd ? q_lrlo1_n : L_NDISP1;
    // m < TAIL: position 0 (column W + TAIL - 1) lies past the frame for the left view
    wire           q_hold0;
    generate
        if (TAIL > 0) begin : g_hold0
            assign q_hold0 = (q_mneg < TAIL8);
        end else begin : g_no_hold0
            assign q_hold0 = 1'b0;
        end
    endgenerate

    // The output side's descriptor FIFO, counted here: its pops come back through registers, so the count
    // is never below the FIFO's (no push into a full FIFO) and desc_full depends on local registers only.
    localparam integer DCW = $clog2(DESC_DEPTH + 1);
    localparam [DCW-1:0] D_DEPTH = DESC_DEPTH[DCW-1:0];
    reg           desc_pop_r, desc_full;
    reg [DCW-1:0] desc_used;
    wire [DCW-1:0] desc_used_nxt = desc_used + {{(DCW-1){1'b0}}, desc_push} - {{(DCW-1){1'b0}}, desc_pop_r};
    always @(posedge clk) begin
        if (rst) begin
            desc_pop_r <= 1'b0; desc_used <= 0; desc_full <= 1'b0;
        end else begin
            desc_pop_r <= desc_pop;
            desc_used  <= desc_used_nxt;
            desc_full  <= (desc_used_nxt == D_DEPTH);
        end
    end

    // ---- what the step (if any) is
    reg step;
    reg start_idle, start_merge, pad, err_set_cfg, err_set_sof, err_set_orphan, clr_discard, go_flush, go_idle, go_drop;
    always @* begin
        s_tready = 1'b0; step = 1'b0; pad = 1'b1;
        start_idle = 1'b0; start_merge = 1'b0;
        err_set_cfg = 1'b0; err_set_sof = 1'b0; err_set_orphan = 1'b0;
        clr_discard = 1'b0; go_flush = 1'b0; go_idle = 1'b0; go_drop = 1'b0;
        case (state)
            S_IDLE: if (s_tvalid) begin
                if (!s_tuser) begin
                    // the rest of a long last line (its frame flushed meanwhile) is dropped up to its tlast
                    // like any long line's; any other pixel here is an orphan
                    s_tready = 1'b1;
                    if (discard) clr_discard = s_tlast;
                    else err_set_orphan = 1'b1;
                end else if (!sof_pend) begin
                    // wait two clocks: c_*, then q_*, take this beat's configuration
                end else if (!q_ok) begin
                    s_tready = 1'b1; err_set_cfg = 1'b1; go_drop = 1'b1;
                end else if (space && !desc_full) begin
                    s_tready = 1'b1; step = 1'b1; pad = 1'b0; start_idle = 1'b1;
                end
            end
            S_RUN: if (tail) begin
                // past the width: a padding step; the rest of a long line is dropped meanwhile
                step = space;
                if (s_tvalid && !s_tuser && discard) begin s_tready = 1'b1; clr_discard = s_tlast; end
            end else if (s_tvalid) begin
                if (s_tuser) begin
                    err_set_sof = 1'b1;               // held (tready low) until the frame is padded out
                end else if (discard) begin
                    s_tready = 1'b1; clr_discard = s_tlast;
                end else if (space) begin
                    s_tready = 1'b1; step = 1'b1; pad = 1'b0;
                end
            end
            S_PADL, S_PADF: step = space;
            S_FLUSH: begin
                if (tail_done && drained && !inc) go_idle = 1'b1;
                else step = space;
            end
            S_END: begin
                if (s_tvalid && s_tuser) begin
                    if (sof_pend) begin                 // (it waits two clocks for q_*, q_same_w)
                        if (!q_ok || !q_same_w) go_flush = 1'b1;
                        else if (space && !desc_full) begin
                            s_tready = 1'b1; step = 1'b1; pad = 1'b0; start_merge = 1'b1;
                        end
                    end
                end else if (s_tvalid) begin
                    s_tready = 1'b1;
                    if (discard) clr_discard = s_tlast;
                    else err_set_orphan = 1'b1;
                end
                if (timed_out && !start_merge) go_flush = 1'b1;
            end
            S_DROP: begin
                if (s_tvalid && !s_tuser) s_tready = 1'b1;
                else if (s_tvalid) go_idle = 1'b1;
            end
            default: go_idle = 1'b1;
        endcase
        if (rst) s_tready = 1'b0;       // no beat is taken in reset (the registers below are reset)
    end

    // ---- the step's position and the frame its centre belongs to
    // old = merged && (yi == 0 || (yi == 1 && xi == 0)): the position completes a centre of the frame
    // before. A register set one step ahead with the flags (below): for the next column and the next row
    // it is old_nxt, after a merged start 1, after a start from idle 0.
    reg             old;

    // The flags {valid, top, bot, botc} of the centre that a raster position completes. For speed they are
    // a register, computed one step ahead for each way the position can move (next column, next row, the
    // start of a merged frame) and picked by the step decision at the end; each is a compare of registers
    // (position, frame sizes and their +-1 kept from the start of frame) with each other or a constant.
    // In OpenCV's terms the centre of position (x, y) is valid when x in [LAGX0, w] and y in [LAGR, h]
    // (x >= LAG; for x = 0 the centre wraps to the row before: w >= LAGX0 and y in (LAGR, h + 1]); the top
    // flag marks y = TOP_ROW, the bottom flag y = h (botc: and h odd). At the positions of a merged frame
    // that still complete centres of the frame before (`old`: rows 0 and 1 of the new frame map to rows
    // h_prev and h_prev + 1), these reduce to constants: h_prev >= BLOCK + 1 > LAGR, TOP_ROW.
    // A frame's first step from idle has no centre, nor has the position after it.
    reg  [3:0]     flags;
    reg  [XW-1:0]  fw_m1;                 // fw - 1
    reg  [YW-1:0]  fh_m1, fh_p1;          // fh - 1, fh + 1
    reg            fw_ok;                 // position 0 completes a valid centre of the row before (without a
                                          // tail: W >= LAGX0; with TAIL = R its column W - 1 is valid)
    reg            fh_tall;               // fh > BLOCK + 1
    wire           start   = start_idle || start_merge;

    // The datapath's position (vx, vy): the raster position whose pixel the datapath receives with the
    // step, and its frame's (the v_ registers). Without a prefilter look-ahead (PF_R = 0) that is the input
    // position itself. With one, it is the input position PF_R rows and PF_R columns back: the datapath's
    // frame starts (v_start_*) at the step of input position (PF_R, PF_R), and until then, after a start from
    // idle, the steps complete no centre (v_pre). Every flag below is the datapath position's.
    wire [XW-1:0]    vx;
    wire [YW-1:0]    vy, v_fh_m1, v_fh_p1;
    wire [DIM_W-1:0] v_fh;
    wire             v_fh_tall, v_fh_prev_odd, v_merged, v_start_idle, v_start_merge, v_pre, v_pre_nxt;
    generate
        if (PF_R == 0) begin : g_vpos_input
            assign vx = xi; assign vy = yi;
            assign v_fh = fh; assign v_fh_m1 = fh_m1; assign v_fh_p1 = fh_p1; assign v_fh_tall = fh_tall;
            assign v_fh_prev_odd = fh_prev_odd; assign v_merged = merged;
            assign v_start_idle = start_idle; assign v_start_merge = start_merge;
            assign v_pre = 1'b0; assign v_pre_nxt = 1'b0;
        end else begin : g_vpos_back
            localparam [XW-1:0] X_PF = PF_R[XW-1:0];
            localparam [YW-1:0] Y_PF = PF_R[YW-1:0];
            reg [XW-1:0]    vx_r;
            reg [YW-1:0]    vy_r, fh_m1_r, fh_p1_r;
            reg [DIM_W-1:0] fh_r;
            reg             fh_tall_r, fh_prev_odd_r, merged_r, pre_r;
            wire at_start = step && !start && xi == X_PF && yi == Y_PF;
            /* verilator lint_off UNUSEDSIGNAL */
            wire unused_prev_odd = fh_prev_odd;     // the datapath frame's own is kept (fh_prev_odd_r)
            /* verilator lint_on UNUSEDSIGNAL */
            assign v_start_idle  = at_start && !merged;
            assign v_start_merge = at_start && merged;
            assign v_pre     = pre_r || start_idle;
            assign v_pre_nxt = start_idle || (pre_r && !v_start_idle);
            always @(posedge clk) begin
                if (rst) begin
                    pre_r <= 1'b1; vx_r <= {XW{1'b0}}; vy_r <= {YW{1'b0}};
                end else begin
                    if (step) pre_r <= v_pre_nxt;
                    if (v_start_idle || v_start_merge) begin
                        fh_r <= fh; fh_m1_r <= fh_m1; fh_p1_r <= fh_p1; fh_tall_r <= fh_tall;
                        fh_prev_odd_r <= fh_r[0]; merged_r <= merged;
                    end
                    if (step) begin
                        if (v_start_idle || v_start_merge) begin
                            vx_r <= {{(XW-1){1'b0}}, 1'b1}; vy_r <= {YW{1'b0}};
                        end else if (vx_r == fws_m1) begin
                            vx_r <= {XW{1'b0}}; vy_r <= vy_r + 1'b1;
                        end else begin
                            vx_r <= vx_r + 1'b1;
                        end
                    end
                end
            end
            assign vx = vx_r; assign vy = vy_r;
            assign v_fh = fh_r; assign v_fh_m1 = fh_m1_r; assign v_fh_p1 = fh_p1_r; assign v_fh_tall = fh_tall_r;
            assign v_fh_prev_odd = fh_prev_odd_r; assign v_merged = merged_r;
        end
    endgenerate
    wire           v_start = v_start_idle || v_start_merge;
    wire           v_last_col = !v_start && (vx == fws_m1);

    wire           old_nxt = v_merged && (vy == 0);            // old at the next position of a running frame
    wire [YW-1:0]  fh_y    = {1'b0, v_fh};
    wire           row_ok  = old_nxt || (vy >= Y_LAGR && vy <= fh_y);   // rows of (x+1, vy) and of (0, vy+1)
    // x+1 in [LAGX0, vhi]
    wire           col_ok  = ({{(LXW-XW){1'b0}}, vx} >= lagx_m1) && ({{(LXW-XW){1'b0}}, vx} < vhi);
    wire           bt_col  = old_nxt || (vy == fh_y);
    wire [3:0]     f_col   = {col_ok && row_ok, !old_nxt && (vy == Y_TOP), bt_col,
                              bt_col && (old_nxt ? v_fh_prev_odd : v_fh[0])};
    wire           bt_row  = !old_nxt && (vy == v_fh_m1);
    // (position 0 completes column W - R - 1 without a tail, column W - 1 with one)
    wire [3:0]     f_row   = {fw_ok && row_ok, !old_nxt && (vy == Y_TOP_M1), bt_row, bt_row && v_fh[0]};
    wire [CWD-1:0] fh_e    = {{(CWD-DIM_W){1'b0}}, v_fh};
    wire [3:0]     f_merge = {1'b0, fh_e == C_TOP, 1'b1, v_fh[0]};   // position (1, 0), centre row fh before
    wire merge_valid = fw_ok && (fh_e > C_LAGR);   // centre (0, fh): the wrap rule at x = 0
    // The left-right check's flag (lrf), one step ahead in the same way: centre x + 1 - LAG in
    // [max(maxD + 1, 0) + m, W)
    // (position x + 1 >= lagl; every position of a row is below W + LAG), and at position 0 column W - 1 of
    // the row before.
    reg            lrf;
    // (with more than BLOCK/2 steps past the width the row's last centre completes inside the row, and
    // position 0 completes none: vx < W + R bounds the row's positions)
    wire           f_col_lr = ({{(LXW-XW){1'b0}}, vx} >= lagl) &&
                              (TAIL <= R || {{(LXW-XW){1'b0}}, vx} < {{(LXW-DIM_W){1'b0}}, fw} + L_R) && row_ok;
    wire           f_row_lr = (TAIL <= R) && fw_lr_ok && row_ok;
    wire           merge_lr = (TAIL <= R) && fw_lr_ok && (fh_e > C_LAGR);
    always @(posedge clk) begin
        if (rst) begin
            flags <= 4'd0; old <= 1'b0; lrf <= 1'b0;
        end else if (step) begin
            flags <= (v_start_idle || v_pre_nxt) ? 4'd0 : v_start_merge ? f_merge : v_last_col ? f_row : f_col;
            old   <= (v_start_idle || v_pre_nxt) ? 1'b0 : v_start_merge ? 1'b1 : old_nxt;
            lrf   <= (v_start_idle || v_pre_nxt || v_start_merge) ? 1'b0 : v_last_col ? f_row_lr : f_col_lr;
        end
    end

    // whether the step completes a valid centre (for the in-flight count): a merged frame's first step
    // completes centre (0, fh) of the frame before; a start from idle completes none
    wire valid_now = (v_start_idle || v_pre) ? 1'b0 : v_start_merge ? merge_valid : flags[3];

    // Column-sum bookkeeping of the incremental cost (sbm_cost_inc). The step at (xi, yi) adds the newest
    // prefiltered row of its column: row yi - 1, or row yi - 2 for xi = 0 (that step carries column W - 1
    // of the row before). k = yi (xi > 0) or yi - 1 (xi = 0): k = 1 starts the sums from this row alone,
    // 2 <= k <= BLOCK adds, any other k adds and drops the row BLOCK up (k <= 0: the previous frame's rows,
    // when frames are merged). A frame's first step (0, 0) has k = -1: for a merged frame, k = h - 1 of the
    // frame before, which drops a row only if that frame has more than BLOCK + 1 rows (fh_tall).
    wire xi_zero = (vx == {XW{1'b0}});
    wire init_xy = xi_zero ? (vy == 2) : (vy == 1);
    wire sub_xy  = xi_zero ? (vy <= 1 || vy > Y_BLOCK1) : (vy == 0 || vy > Y_BLOCK);

    // ---- the step register: data registered as it is, the step's own choices (pad, start) applied after
    // The configuration of the step's centre is kept by the core, after its step registers (so that the
    // start decision drives no configuration bank): a frame's own, the frame before's while st_old (never at
    // a merged start: yi is then the old frame's height), and st_cfg_new at a start from idle.
    reg [XW-1:0]  p_xi, p_vx;
    reg [15:0]    p_pix;
    reg [3:0]     p_flags, p_fmerge;
    reg           p_pad, p_start, p_first, p_old, p_init_xy, p_sub_xy, p_fh_tall, p_pf_first, p_pf_last;
    reg           p_lrf, p_merge_lr, p_cend, p_hold, p_trk, p_cpt, p_lcl, p_lc0, p_tail, p_tail0;
    reg [CFG_W-1:0] p_cfg_new, q_cfg, cfg_pend;
    always @* begin
        q_cfg = {CFG_W{1'b0}};
        q_cfg[SBM_CFG_CAP_LO +: SBM_CFG_CAP_W]   = q_cap;
        q_cfg[SBM_CFG_TEX_LO +: SBM_CFG_TEX_W]   = q_tex;
        q_cfg[SBM_CFG_UNIQ_LO +: SBM_CFG_UNIQ_W] = q_uniq;
        q_cfg[SBM_CFG_FB_LO +: SBM_CFG_FB_W]     = q_fb;
        q_cfg[SBM_CFG_MIND_LO +: SBM_CFG_MIND_W] = q_mind;
        q_cfg[SBM_CFG_LRON_LO +: SBM_CFG_LRON_W] = q_lr_on;
        q_cfg[SBM_CFG_LRMAX_LO +: SBM_CFG_LRMAX_W] = q_lr_max;
    end
    always @(posedge clk) begin
        st_step   <= step && !rst;
        p_pad     <= pad;
        p_start   <= v_start;
        p_first   <= v_start_idle;
        p_pf_first <= start || (yi == {YW{1'b0}});
        p_pf_last  <= !start && (yi == fh_m1);
        p_old     <= old;
        p_xi      <= xi;
        p_vx      <= vx;
        p_pix     <= s_tdata;
        p_flags   <= flags;
        p_fmerge  <= {merge_valid, f_merge[2:0]};
        p_init_xy <= init_xy;
        p_sub_xy  <= sub_xy;
        p_fh_tall <= v_fh_tall;
        p_cfg_new <= (PF_R == 0) ? q_cfg : cfg_pend;
        // the left-right check's flags (LR_CHECK = 1); a start steps position 0
        p_lrf      <= lrf;
        p_merge_lr <= merge_lr;
        // (the datapath position's column: a datapath start steps position 0)
        p_cend     <= (TAIL > 0) && !v_start && ({{(LXW-XW){1'b0}}, vx} == {{(LXW-DIM_W){1'b0}}, fw});
        p_hold     <= (TAIL > 0) && ((v_start || xi_zero) ? hold0 : ({{(LXW-XW){1'b0}}, vx} > hold_lim));
        p_trk      <= (TAIL > 0) && ((v_start || xi_zero) ? c_trk0 :
                                     ({{(LXW-XW){1'b0}}, vx} >= c_trk_lo && {{(LXW-XW){1'b0}}, vx} < c_trk_hi));
        p_cpt      <= (TAIL > 0) && !v_start && ({{(LXW-XW){1'b0}}, vx} == c_cpt);
        p_lcl      <= (MIN_DISP_MIN < 0) && !v_start && !xi_zero && ({{(LXW-XW){1'b0}}, vx} <= {{(LXW-8){1'b0}}, fmneg});
        p_lc0      <= (MIN_DISP_MIN < 0) && !v_start && (vx == {{(XW-1){1'b0}}, 1'b1});
        // (the input position's: the prefilter's)
        p_tail     <= (TAIL > 0) && !start && tail;
        p_tail0    <= (TAIL > 0) && !start && ({{(LXW-XW){1'b0}}, xi} == {{(LXW-DIM_W){1'b0}}, fw});
    end
    // (the input position's column: a start steps column 0)
    reg p_in_start;
    always @(posedge clk) p_in_start <= start;
    // the configuration word sampled at the input's start of frame, held until the datapath's (PF_R > 0); it
    // is loaded a clock after the start, from a copy of the word, so that the start decision drives no
    // enable of these flip-flops
    reg [CFG_W-1:0] q_cfg_d;
    always @(posedge clk) q_cfg_d <= q_cfg;
    always @(posedge clk) if (p_in_start) cfg_pend <= q_cfg_d;
    assign st_xi      = p_in_start ? {XW{1'b0}} : p_xi;
    assign st_vx      = p_start ? {XW{1'b0}} : p_vx;
    assign st_pf_first = p_pf_first;
    assign st_pf_last  = p_pf_last;
    assign st_pix     = p_pad ? 16'd0 : p_pix;
    assign {st_valid, st_top, st_bot, st_botc} = p_first ? 4'd0 : p_start ? p_fmerge : p_flags;
    assign st_init    = !p_start && p_init_xy;
    assign st_sub     = p_start ? p_fh_tall : p_sub_xy;
    assign st_cfg_new = p_cfg_new;
    assign st_start   = p_start;
    assign st_first   = p_first;
    assign st_old     = p_old;
    assign st_lr      = p_first ? 1'b0 : p_start ? p_merge_lr : p_lrf;
    assign st_cend    = p_cend;
    assign st_hold    = p_hold;
    assign st_trk     = p_trk;
    assign st_cpt     = p_cpt;
    assign st_lcl     = p_lcl;
    assign st_lc0     = p_lc0;
    assign st_tail    = p_tail;
    assign st_tail0   = p_tail0;

    assign desc_push = start_idle || start_merge;
    assign desc_w    = q_width;
    assign desc_h    = q_height;
    assign desc_mind = q_mind;
    // busy: a frame is being taken in or its centres are still in the pipeline. A frame dropped for its
    // configuration (S_DROP) is not: resetting then loses nothing.
    assign busy      = (state != S_IDLE && state != S_DROP) || !drained || inc;
    wire [IFW-1:0] inflight_nxt = inflight + {{(IFW-1){1'b0}}, inc} - {{(IFW-1){1'b0}}, push};

    // ---- position after this step
    // (a frame that starts has q_width, q_height >= BLOCK + 1: its first step is neither)
    wire run_last_col = (xi == fw_m1);          // the row's last input column
    wire run_row_end  = (xi == fws_m1);         // the row's last position (the last column without a tail)
    wire run_last_row = (yi == fh_m1);
    wire last_col = !start && run_last_col;
    wire row_end  = !start && run_row_end;
    wire last_row = !start && run_last_row;
    wire input_step = step && !pad;

    always @(posedge clk) begin
        if (rst) begin
            state <= S_IDLE; xi <= 0; yi <= 0; merged <= 1'b0; discard <= 1'b0; tail_done <= 1'b0;
            timer <= 0; timed_out <= 1'b0; inflight <= 0; drained <= 1'b1; inc <= 1'b0; err <= 5'd0;
            fw <= 0; fh <= 0; fh_prev_odd <= 1'b0; fmind <= 0; lagx_m1 <= 0; fws_m1 <= 0; tail <= 1'b0;
            lagl <= 0; fw_lr_ok <= 1'b0; c_trk_lo <= 0; c_trk_hi <= 0; c_cpt <= 0; c_trk0 <= 1'b0;
            fmneg <= 0; vhi <= 0; hold_lim <= 0; hold0 <= 1'b0;
            fw_m1 <= 0; fh_m1 <= 0; fh_p1 <= 0; fw_ok <= 1'b0; fh_tall <= 1'b0;
        end else begin
            inc <= step && valid_now;
            inflight <= inflight_nxt;
            // inflight_nxt == 0 without its adder: 0 and no change, or 1 and a push only
            drained  <= (inflight == {IFW{1'b0}} && inc == push) ||
                        (inflight == {{(IFW-1){1'b0}}, 1'b1} && !inc && push);
            if (err_clear) err <= 5'd0;
            else err <= err | {err_set_orphan, err_set_sof, 1'b0, 1'b0, err_set_cfg} |
                              {2'b00, input_step && last_col && !s_tlast, input_step && !last_col && s_tlast, 1'b0};
            if (state == S_END) begin
                timer <= timer + ((timer == 8'hFF) ? 8'd0 : 8'd1);
                timed_out <= timed_out || ({1'b0, timer} + 9'd1 >= {1'b0, WAIT_MAX});
            end
            if (clr_discard) discard <= 1'b0;
            if (go_drop) state <= S_DROP;
            if (go_idle) state <= S_IDLE;
            if (err_set_sof) state <= S_PADF;
            if (go_flush) begin state <= S_FLUSH; tail_done <= 1'b0; end

            if (start_idle || start_merge) begin
                fh <= q_height;
                fh_prev_odd <= fh[0];
                fw <= q_width;
                fw_m1 <= q_width[XW-1:0] - 1'b1;
                fh_m1 <= {1'b0, q_height} - 1'b1;
                fh_p1 <= {1'b0, q_height} + 1'b1;
                fw_ok <= (TAIL == 0) ? ({{(LXW-DIM_W){1'b0}}, q_width} >= q_lagx0)
                                     : (TAIL == R) && q_n_r && (q_wt >= q_lagx0);
                fmind <= q_mind;
                fmneg <= q_mneg;
                lagx_m1 <= q_lagx0 - 1'b1;
                vhi <= {{(LXW-DIM_W){1'b0}}, q_width} + {{(LXW-8){1'b0}}, q_vadd};
                hold_lim <= {{(LXW-DIM_W){1'b0}}, q_width} + {{(LXW-8){1'b0}}, q_mneg};
                hold0 <= q_hold0;
                fws_m1 <= q_width[XW-1:0] + X_TAIL_M1;
                lagl <= q_lagl;
                fw_lr_ok <= ({{(LXW-DIM_W){1'b0}}, q_width} >= q_lrlo1);
                c_trk_lo <= L_NDISP1 + {{(LXW-8){1'b0}}, q_mpos};
                c_trk_hi <= {{(LXW-DIM_W){1'b0}}, q_width} + {{(LXW-8){1'b0}}, q_mpos} + 1'b1;
                c_cpt <= L_NDISP1 + {{(LXW-8){1'b0}}, q_mpos} - L_R;
                c_trk0 <= (TAIL > 0) && (q_mpos >= TAIL8);
                fh_tall <= ({1'b0, q_height} > Y_BLOCK1);
                merged <= start_merge;
                discard <= 1'b0;
            end

            if (step) begin
                // advance the raster position: the increments do not wait for the start decision, which
                // only picks among them (a start steps (0, 0) and moves to (1, 0))
                if (start) begin
                    xi <= {{(XW-1){1'b0}}, 1'b1};
                    yi <= {YW{1'b0}};
                end else if (run_row_end) begin
                    xi <= 0;
                    yi <= yi + 1'b1;
                end else begin
                    xi <= xi + 1'b1;
                end
                // the tail starts after the last input column (a start steps column 0: no tail)
                tail <= (TAIL > 0) && !start && !run_row_end && (run_last_col || tail);
                if (state == S_FLUSH && xi_zero && vy == v_fh_p1) tail_done <= 1'b1;
                // where the frame goes next
                if (state != S_FLUSH) begin
                    if (row_end && last_row) begin
                        state <= S_END; timer <= 0; timed_out <= (WAIT_MAX == 8'd0);
                        if (input_step && !s_tlast) discard <= 1'b1;
                    end else if (input_step && s_tlast && !last_col) begin
                        state <= S_PADL;
                    end else if (input_step && !s_tlast && last_col) begin
                        state <= S_RUN; discard <= 1'b1;
                    end else if (state == S_PADL && last_col) begin
                        state <= S_RUN;
                    end else if (start_idle || start_merge) begin
                        state <= S_RUN;
                    end
                end
            end
        end
    end

`ifdef VERILATOR
    // Functional cover points for make coverage (Verilator --coverage-user; other tools skip them): each
    // framing fault, each state transition, the flush, merged frames, a full descriptor FIFO.
    cover property (@(posedge clk) !rst && err_set_cfg);
    cover property (@(posedge clk) !rst && input_step && !last_col && s_tlast);     // short line
    cover property (@(posedge clk) !rst && input_step && last_col && !s_tlast);     // long line
    cover property (@(posedge clk) !rst && err_set_sof);
    cover property (@(posedge clk) !rst && err_set_orphan);
    cover property (@(posedge clk) !rst && err_clear && err != 5'd0);
    cover property (@(posedge clk) !rst && start_idle);
    cover property (@(posedge clk) !rst && start_merge);
    cover property (@(posedge clk) !rst && go_flush && timed_out);                  // flush after the wait
    cover property (@(posedge clk) !rst && go_flush && !timed_out);                 // flush for a new size
    cover property (@(posedge clk) !rst && desc_full);
    cover property (@(posedge clk) !rst && state == S_RUN && step && last_col && last_row);  // RUN -> END
    cover property (@(posedge clk) !rst && state == S_RUN && input_step && s_tlast && !last_col);  // -> PADL
    cover property (@(posedge clk) !rst && state == S_PADL && step && last_col);    // PADL -> RUN
    cover property (@(posedge clk) !rst && state == S_PADF && step && last_col && last_row);  // PADF -> END
    cover property (@(posedge clk) !rst && state == S_FLUSH && go_idle);            // FLUSH -> IDLE
    cover property (@(posedge clk) !rst && state == S_DROP && go_idle);             // DROP -> IDLE
    cover property (@(posedge clk) !rst && state == S_END && s_tvalid && !s_tuser && discard);  // long last line
`endif

`ifdef FORMAL
    // Bounded checks (tb/formal/sbm_input_ctrl.sby) under any AXI4-Stream input and any configuration:
    // the back end takes descriptors and pushes results at any time, but only those that exist. Then: no
    // beat is taken in reset; a frame starts only on an accepted start-of-frame beat with a configuration in
    // range, and never into a full descriptor FIFO; the fault flags are sticky until err_clear, which clears
    // all five; and a frame whose last pixel is in returns to idle within a bound.
    reg f_past_valid = 1'b0;
    always @(posedge clk) f_past_valid <= 1'b1;
    always @(*) if (!f_past_valid) assume(rst);

    always @(posedge clk) if (f_past_valid && !$past(rst) && $past(s_tvalid && !s_tready)) begin
        assume(s_tvalid);
        assume({s_tdata, s_tuser, s_tlast} == $past({s_tdata, s_tuser, s_tlast}));
    end
    reg [2:0]     f_desc;           // descriptors pushed and not yet taken by the output side
    reg [IFW-1:0] f_results;        // valid centres stepped and not yet pushed
    always @(posedge clk) begin
        if (rst) begin
            f_desc <= 0; f_results <= 0;
        end else begin
            f_desc    <= f_desc + desc_push - desc_pop;
            f_results <= f_results + (st_step && st_valid) - push;
        end
    end
    always @(*) begin
        if (f_desc == 0 || rst) assume(!desc_pop);
        if (f_results == 0 || rst) assume(!push);
    end

    always @(*) if (f_past_valid) begin
        if (rst) assert(!s_tready);
        if (desc_push && !rst) begin
            assert(s_tvalid && s_tready && s_tuser);                 // on an accepted start of frame
            assert(q_ok);
            assert(desc_w >= MIN_DIM && desc_w <= MAX_W && desc_h >= MIN_DIM);
            assert(f_desc < DESC_DEPTH);                             // never into a full FIFO
        end
    end
    always @(posedge clk) if (f_past_valid && !$past(rst) && !rst) begin
        if ($past(err_clear)) assert(err == 5'd0);
        else                  assert((err & $past(err)) == $past(err));
    end

    // The bound: once a frame's last pixel is in (S_END, then S_FLUSH), with the input quiet, space, and
    // every result pushed a clock after its step (a back end without stalls), the block is back in idle
    // within FLUSH_WAIT, the flush row and the drain. (Inside a frame it waits for its pixels, as it must.)
    reg [7:0] f_quiet;              // clocks in S_END / S_FLUSH with a quiet input and a flowing back end
    always @(posedge clk) begin
        if (rst || !(state == S_END || state == S_FLUSH) || s_tvalid || !space || (f_results != 0 && !push))
            f_quiet <= 0;
        else if (f_quiet != 8'hFF)
            f_quiet <= f_quiet + 1'b1;
    end
    // FLUSH_WAIT, the flush row (MAX_WIDTH + TAIL + 1 steps) and the drain: tight without a tail, the cover
    // below reaches F_BOUND - 1 (13 clocks for the parameters of the .sby file); with one (LR_CHECK) the
    // row's last valid centre completes before the row's end, so the bound is not tight then.
    localparam integer F_BOUND = FLUSH_WAIT + MAX_WIDTH + TAIL + 7 + PF_R * (MAX_WIDTH + TAIL + 1);
    always @(*) if (f_past_valid && !rst) assert(f_quiet < F_BOUND);

    always @(posedge clk) if (f_past_valid && !rst) begin
        cover(state == S_END);
        cover(state == S_FLUSH);
        cover($past(state == S_FLUSH) && state == S_IDLE);
        cover(err[3]);              // a start of frame inside a frame
        cover(err[2] && err[1]);    // a long line and a short line
        cover(start_merge);         // back-to-back frames merged
    end
    // the bound's antecedent: the longest quiet tail reached (with a look-ahead: a tail longer than the
    // bound without one, so the look-ahead's flush rows are run)
    generate
        if (PF_R == 0) begin : g_cover_tight
            always @(posedge clk) if (f_past_valid && !rst) cover(f_quiet == F_BOUND - 1);
        end else begin : g_cover_longer
            always @(posedge clk) if (f_past_valid && !rst) cover(f_quiet == FLUSH_WAIT + MAX_WIDTH + TAIL + 7);
        end
    endgenerate
`endif
endmodule
`default_nettype wire
