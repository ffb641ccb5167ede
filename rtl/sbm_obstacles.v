// sbm_obstacles: obstacles per column band, the "too close" flag of every pixel and the point query, on the
// core's output stream (models/obstacles.py is the reference, bit for bit).
//
// The frame's width is split into NBANDS equal bands: band b holds the columns [b W / NBANDS, (b+1) W /
// NBANDS) (integer division; a band is empty when W < NBANDS). A pixel counts when its depth is valid
// (> 0) and it lies inside the region of interest [x0, x1) x [y0, y1). Per band and frame: the smallest
// counted depth and the first pixel in raster order that has it, the number of counted pixels with depth <
// near, and `blocked` when that number is at least max(min_pixels, 1). Per frame: the frame number (output
// frames since reset, from 0), the pixels counted, the nearest band (the lowest index among the bands
// whose minimum is the frame's smallest) and the query pixel's disparity, depth and validity (depth > 0;
// all 0 when the point lies outside the frame).
//
// Settings: sampled as the core samples its own, for the frame whose start is accepted on the input side
// (frame_push, with the values of the clock before), and carried to the output side in a four-entry FIFO
// (the descriptor FIFO's two entries, the frame being emitted, one spare), whose head a frame's first
// output beat takes (it is popped in the clock after). The band edges are computed at sampling time, so the
// output side has no multiplier.
// Pixels: the input beat passes to m_* through two sbm_skid register slices (latency 2 clocks, one beat
// per clock; the first so that the flag's compares start from registers here) with m_tnear = the pixel
// counts and its depth < near.
// Records: after the frame's last beat has passed, NBANDS band records and one frame record (tlast), one
// 128-bit beat each (fields: sbm_pipeline.vh SBM_REC_*), through another register slice: the first is
// offered 5 clocks after the last pixel left the input slice, one per clock while r_tready is high. The
// frame's results are copied into a snapshot, so the next frame's pixels never wait for the record reader.
// A frame that ends while the snapshot still holds records not taken (a reader slower than one frame) has
// its records dropped: rec_drop pulses, and the frame numbers of the records that follow show the gap. A reset
// discards the records not yet taken (a packet it cuts has no frame record).
// Pipeline: the accepted beat's flags (stage A), its band as a one-hot compare with the band edges (B), each
// band's running minimum and count (C), the snapshot; one pixel and one record per clock.
// busy: a pixel or a record is held here (in either slice), or a frame's results are on their way to the
// records.
`default_nettype none
module sbm_obstacles #(
    parameter integer DIM_W  = 12,   // width of the frame-size, region and query settings, at most 16
    parameter integer NBANDS = 8,    // column bands, a power of two, 1 .. 16
    parameter integer DW     = 32    // pixel beat: {depth[15:0], disparity[15:0]} in its low 32 bits
) (
    input  wire             clk,
    input  wire             rst,
    // settings, sampled at frame_push (a start of frame accepted on the input side)
    input  wire [DIM_W-1:0] cfg_width,
    input  wire [15:0]      cfg_near,        // the "too close" threshold, in the depth unit
    input  wire [23:0]      cfg_min_pixels,  // pixels nearer than cfg_near that make a band blocked
    input  wire [DIM_W-1:0] cfg_roi_x0,      // region of interest [x0, x1) x [y0, y1)
    input  wire [DIM_W-1:0] cfg_roi_y0,
    input  wire [DIM_W-1:0] cfg_roi_x1,
    input  wire [DIM_W-1:0] cfg_roi_y1,
    input  wire [DIM_W-1:0] cfg_query_x,     // the query point
    input  wire [DIM_W-1:0] cfg_query_y,
    input  wire             frame_push,
    // pixels in (sbm_output's port)
    input  wire [DW-1:0]    s_tdata,
    input  wire             s_tvalid,
    output wire             s_tready,
    input  wire             s_tuser,
    input  wire             s_tlast,
    input  wire             s_teof,
    // pixels out, with the flag
    output wire [DW-1:0]    m_tdata,
    output wire             m_tvalid,
    input  wire             m_tready,
    output wire             m_tuser,
    output wire             m_tlast,
    output wire             m_teof,
    output wire             m_tnear,
    // records
    output wire [127:0]     r_tdata,
    output wire             r_tvalid,
    input  wire             r_tready,
    output wire             r_tlast,
    output reg              rec_drop,
    output wire             busy
);

    // ---- the input register slice: the pixel beat's logic below (the too-close compare of its depth, the
    // position's region compares) starts from these registers, not from sbm_output's port across the die
    wire [DW-1:0] i_tdata;
    wire          i_tvalid, i_tready, i_tuser, i_tlast, i_teof;
    sbm_skid #(.W(DW + 3)) u_in (
        .clk(clk), .rst(rst),
        .s_data({s_teof, s_tlast, s_tuser, s_tdata}), .s_valid(s_tvalid), .s_ready(s_tready),
        .m_data({i_teof, i_tlast, i_tuser, i_tdata}), .m_valid(i_tvalid), .m_ready(i_tready)
`ifdef SBM_FORMAL_PORTS
        , .f_skid_valid(), .f_skid_data(), .f_valid_ce(), .f_rdy()
`endif
    );
`include "sbm_pipeline.vh"
    localparam integer L     = (NBANDS <= 1) ? 0 : $clog2(NBANDS);
    localparam integer CNT_W = 2 * DIM_W;                // pixel counts of a frame
    localparam integer BIW   = $clog2(NBANDS + 1);                  // record index 0 .. NBANDS
    generate
        `SBM_REQUIRE(g_bad_nbands, NBANDS >= 1 && NBANDS <= 16 && (NBANDS & (NBANDS - 1)) == 0,
                     "sbm_obstacles: NBANDS must be a power of two, 1 .. 16")
        `SBM_REQUIRE(g_bad_dim_w, DIM_W >= 4 && DIM_W <= 16, "sbm_obstacles: DIM_W must be 4 .. 16")
        `SBM_REQUIRE(g_bad_rec_w, SBM_REC_W == 128, "sbm_obstacles: the record is 128 bits")
        `SBM_REQUIRE(g_bad_dw, DW >= 32, "sbm_obstacles: DW must hold {depth, disparity}")
    endgenerate

    // ---- the settings word of a frame: band edges (edge 0 is 0), near, min_pixels, region, query
    localparam integer E_LO  = 0,                 E_W = NBANDS * DIM_W;
    localparam integer NR_LO = E_LO + E_W;
    localparam integer MP_LO = NR_LO + 16;
    localparam integer X0_LO = MP_LO + 24;
    localparam integer Y0_LO = X0_LO + DIM_W;
    localparam integer X1_LO = Y0_LO + DIM_W;
    localparam integer Y1_LO = X1_LO + DIM_W;
    localparam integer QX_LO = Y1_LO + DIM_W;
    localparam integer QY_LO = QX_LO + DIM_W;
    localparam integer SIDE_W = QY_LO + DIM_W;

    // edge k = k * W / NBANDS: the constant multiple as shifts and adds (no multiplier block)
    function [DIM_W+4:0] times(input [DIM_W-1:0] w, input integer kk);
        integer bit_i;
        begin
            times = {(DIM_W+5){1'b0}};
            for (bit_i = 0; bit_i < 5; bit_i = bit_i + 1)
                if (((kk >> bit_i) & 1) != 0) times = times + ({5'd0, w} << bit_i);
        end
    endfunction
    wire [E_W-1:0] edges_now;
    genvar k;
    generate
        for (k = 0; k < NBANDS; k = k + 1) begin : g_edge
            /* verilator lint_off UNUSEDSIGNAL */
            wire [DIM_W+4:0] prod = times(cfg_width, k);
            /* verilator lint_on UNUSEDSIGNAL */
            assign edges_now[k * DIM_W +: DIM_W] = prod[L +: DIM_W];
        end
    endgenerate
    reg [SIDE_W-1:0] q_side;
    always @(posedge clk)
        q_side <= {cfg_query_y, cfg_query_x, cfg_roi_y1, cfg_roi_x1, cfg_roi_y0, cfg_roi_x0, cfg_min_pixels,
                   cfg_near, edges_now};

    wire              fire = i_tvalid && i_tready;
    wire              sof_fire = fire && i_tuser;
    // the head is popped the clock after the frame's first beat took it (head_r holds it then), from a
    // register: the handshake, whose loads spread over the stage, does not drive the FIFO's pointers and
    // flags (A-norm-all's worst path on e1d81c8: u_pix's s_ready -> fire -> rd_en -> full, 107 tiles).
    // The FIFO holds the entry one clock longer; its spare entry covers that.
    reg               side_pop;
    always @(posedge clk) side_pop <= !rst && sof_fire;
    wire [SIDE_W-1:0] side_head;
    wire              side_empty;
    /* verilator lint_off UNUSEDSIGNAL */
    wire              side_full;
    wire [2:0]        side_count;
    /* verilator lint_on UNUSEDSIGNAL */
    sbm_fifo #(.WIDTH(SIDE_W), .DEPTH(4), .AW(2)) u_side (
        .clk(clk), .rst(rst), .wr_en(frame_push), .wr_data(q_side), .rd_en(side_pop), .rd_data(side_head),
        .empty(side_empty), .full(side_full), .count(side_count)
`ifdef SBM_FORMAL_PORTS
        , .f_wp(), .f_rp(), .f_next()
`endif
    );
`ifndef SYNTHESIS
    reg head_new;        // the head changed in the clock before (head_r does not hold it yet)
    always @(posedge clk) head_new <= rst || side_pop || (frame_push && side_empty);
    always @(posedge clk)
        if (!rst && ((sof_fire && (side_empty || head_new)) || (frame_push && side_full)))
            $fatal(1, "sbm_obstacles: the settings FIFO %s", side_full && frame_push ? "overflowed"
                   : "head was not ready at a frame's first beat");
`endif

    // ---- the beat's position and settings (a frame's first beat uses the FIFO's head, registered: head_r,
    // later beats `cur`). The head changes at a pop (the clock after a frame's first beat, at least BLOCK + 1
    // rows of beats before the next one) and at a push into the empty FIFO (an input start of frame, several
    // clocks before that frame's first output beat can reach this stage), so head_r holds the head then.
    // The flags are computed for both (the head's at position (0, 0), cur's at (xc, yc)) from registers
    // and then one of each pair is taken by i_tuser, so that i_tuser drives a few one-bit multiplexers
    // and no compare waits for a settings word it selects.
    /* verilator lint_off UNUSEDSIGNAL */
    reg  [SIDE_W-1:0] cur, head_r;        // (edge 0 is 0, never read)
    /* verilator lint_on UNUSEDSIGNAL */
    reg  [DIM_W-1:0]  xc, yc;
    wire [DIM_W-1:0]  px = i_tuser ? {DIM_W{1'b0}} : xc;
    wire [DIM_W-1:0]  py = i_tuser ? {DIM_W{1'b0}} : yc;
    wire [15:0]       dep = i_tdata[31:16];
    wire roi_h  = head_r[X0_LO +: DIM_W] == {DIM_W{1'b0}} && head_r[X1_LO +: DIM_W] != {DIM_W{1'b0}}
                  && head_r[Y0_LO +: DIM_W] == {DIM_W{1'b0}} && head_r[Y1_LO +: DIM_W] != {DIM_W{1'b0}};
    wire roi_c  = xc >= cur[X0_LO +: DIM_W] && xc < cur[X1_LO +: DIM_W] && yc >= cur[Y0_LO +: DIM_W]
                  && yc < cur[Y1_LO +: DIM_W];
    wire qhit_h = head_r[QX_LO +: DIM_W] == {DIM_W{1'b0}} && head_r[QY_LO +: DIM_W] == {DIM_W{1'b0}};
    wire qhit_c = xc == cur[QX_LO +: DIM_W] && yc == cur[QY_LO +: DIM_W];
    wire near_h = dep < head_r[NR_LO +: 16];
    wire near_c = dep < cur[NR_LO +: 16];
    wire counted = dep != 16'd0 && (i_tuser ? roi_h : roi_c);
    wire close   = counted && (i_tuser ? near_h : near_c);
    wire qhit    = i_tuser ? qhit_h : qhit_c;
    always @(posedge clk) begin
        if (rst) begin
            xc <= 0; yc <= 0;
        end else if (fire) begin
            xc <= i_tlast ? {DIM_W{1'b0}} : px + 1'b1;
            yc <= i_tlast ? py + 1'b1 : py;
        end
        if (sof_fire) cur <= head_r;
        head_r <= side_head;
    end

    sbm_skid #(.W(DW + 4)) u_pix (
        .clk(clk), .rst(rst),
        .s_data({close, i_teof, i_tlast, i_tuser, i_tdata}), .s_valid(i_tvalid), .s_ready(i_tready),
        .m_data({m_tnear, m_teof, m_tlast, m_tuser, m_tdata}), .m_valid(m_tvalid), .m_ready(m_tready)
`ifdef SBM_FORMAL_PORTS
        , .f_skid_valid(), .f_skid_data(), .f_valid_ce(), .f_rdy()
`endif
    );

    // ---- stage A: the accepted beat's flags
    reg             a_v, a_sof, a_eof, a_counted, a_close, a_qhit;
    reg [DIM_W-1:0] a_x, a_y;
    reg [15:0]      a_dep, a_disp;
    always @(posedge clk) begin
        a_v <= !rst && fire;
        a_sof <= i_tuser; a_eof <= i_teof; a_counted <= counted; a_close <= close; a_qhit <= qhit;
        a_x <= px; a_y <= py; a_dep <= dep; a_disp <= i_tdata[15:0];
    end

    // ---- stage B: the beat's band (one-hot: its column is at or past band b's edge and before b+1's)
    wire [NBANDS:0] ge;
    generate
        for (k = 0; k <= NBANDS; k = k + 1) begin : g_ge
            if (k == 0) begin : g0
                assign ge[k] = 1'b1;
            end else if (k == NBANDS) begin : gn
                assign ge[k] = 1'b0;
            end else begin : gk
                assign ge[k] = a_x >= cur[E_LO + k * DIM_W +: DIM_W];
            end
        end
    endgenerate
    reg              b_v, b_sof, b_eof, b_counted, b_qhit;
    reg [NBANDS-1:0] b_sel;
    reg [DIM_W-1:0]  b_x, b_y;
    reg [15:0]       b_dep, b_disp;
    reg [23:0]       b_minpix;      // the frame's min_pixels, taken at its first beat
    // each band's near-count operands, its own registers: {the beat is its and close, a frame's first beat},
    // so that the count's adder starts beside it, not at b_sel and b_sof, whose other loads spread over the
    // die (A's worst path on da3a8a7: b_sel -> 101 tiles -> cnt). The first-beat copies are equal: each is a
    // process of its own with `keep`, and so is b_sof's, or Yosys merges them into one flip-flop.
    wire [NBANDS-1:0] sel_now = ge[NBANDS-1:0] & ~ge[NBANDS:1];
    reg  [NBANDS-1:0] b_inc, b_fst;
    always @(posedge clk) b_inc <= sel_now & {NBANDS{a_close}};
    genvar fk;
    generate
        for (fk = 0; fk < NBANDS; fk = fk + 1) begin : g_fst
            (* keep *) always @(posedge clk) b_fst[fk] <= a_sof;
        end
    endgenerate
    (* keep *) always @(posedge clk) b_sof <= a_sof;
    always @(posedge clk) begin
        b_v <= !rst && a_v;
        b_sel <= sel_now;
        b_eof <= a_eof; b_counted <= a_counted; b_qhit <= a_qhit;
        b_x <= a_x; b_y <= a_y; b_dep <= a_dep; b_disp <= a_disp;
        if (a_v && a_sof) b_minpix <= cur[MP_LO +: 24];
    end

    // ---- stage C: each band's running results (a frame's first beat starts them afresh)
    reg [NBANDS-1:0]        has;
    reg [NBANDS*16-1:0]     mind;
    reg [NBANDS*DIM_W-1:0]  mx, my;
    reg [NBANDS*CNT_W-1:0]  cnt;
    generate
        for (k = 0; k < NBANDS; k = k + 1) begin : g_band
            wire             base_has = !b_sof && has[k];
            wire [CNT_W-1:0] base_cnt = b_fst[k] ? {CNT_W{1'b0}} : cnt[k * CNT_W +: CNT_W];
            wire             mine = b_sel[k] && b_counted;
            wire             take = mine && (!base_has || b_dep < mind[k * 16 +: 16]);
            always @(posedge clk) if (b_v) begin
                has[k] <= base_has || mine;
                cnt[k * CNT_W +: CNT_W] <= base_cnt + {{(CNT_W-1){1'b0}}, b_inc[k]};
                if (take) begin
                    mind[k * 16 +: 16] <= b_dep;
                    mx[k * DIM_W +: DIM_W] <= b_x;
                    my[k * DIM_W +: DIM_W] <= b_y;
                end
            end
        end
    endgenerate
    reg [CNT_W-1:0] tot;
    reg             qh;
    reg [15:0]      qd, qz;
    reg [23:0]      c_minpix;
    reg             c_eof;          // the frame's last beat was taken into the bands in the clock before
    always @(posedge clk) begin
        if (b_v) begin
            tot <= (b_sof ? {CNT_W{1'b0}} : tot) + {{(CNT_W-1){1'b0}}, b_counted};
            if (b_qhit) begin
                qh <= 1'b1; qd <= b_disp; qz <= b_dep;
            end else if (b_sof) begin
                qh <= 1'b0; qd <= 16'd0; qz <= 16'd0;
            end
            if (b_sof) c_minpix <= b_minpix;
        end
        c_eof <= !rst && b_v && b_eof;
    end

    // ---- the snapshot of a finished frame, and the records read from it. The band records shift down
    // by one band at each record taken, so the record offered is always band 0's fields (no multiplexer);
    // `blocked` is decided at the snapshot.
    localparam integer BF = 1 + 1 + 16 + DIM_W + DIM_W + CNT_W;     // has, blocked, min, x, y, near count
    wire [NBANDS*BF-1:0] bands_now;
    generate
        for (k = 0; k < NBANDS; k = k + 1) begin : g_snap
            wire [CNT_W-1:0] n = cnt[k * CNT_W +: CNT_W];
            wire blocked = n != {CNT_W{1'b0}} && {{(32-CNT_W){1'b0}}, n} >= {8'd0, c_minpix};
            assign bands_now[k * BF +: BF] = {has[k], blocked, mind[k * 16 +: 16], mx[k * DIM_W +: DIM_W],
                                               my[k * DIM_W +: DIM_W], n};
        end
    endgenerate
    reg                     snap_v;
    reg [NBANDS*BF-1:0]     s_band;
    reg [CNT_W-1:0]         s_tot;
    reg                     s_qv;
    reg [15:0]              s_qd, s_qz;
    reg [31:0]              fnum, s_fnum;
    reg [BIW-1:0]           ridx;
    reg                     s_last;          // the frame record is the one offered
    reg                     nb_has;
    reg [15:0]              nb_min, nb_idx;
    // take: the band record offered (band 0) is nearer than the nearest so far (or the first with a pixel).
    // It is decided one record ahead, from band 1 and the nearest as it will be after this record, so that
    // the nearest's registers load on a flip-flop, not on a compare (the compare's carry chain would drive
    // their enable and rec_push's wide fan-out across the die)
    reg                     take;
    wire                    rs_ready;
    wire                    rec_push = snap_v && rs_ready;
    wire                    r_has = s_band[BF-1];
    wire                    r_blk = s_band[BF-2];
    wire [15:0]             r_min = s_band[BF-3 -: 16];
    wire [DIM_W-1:0]        r_x   = s_band[CNT_W + DIM_W +: DIM_W];
    wire [DIM_W-1:0]        r_y   = s_band[CNT_W +: DIM_W];
    wire [CNT_W-1:0]        r_cnt = s_band[0 +: CNT_W];
    localparam [BIW-1:0]    LAST_IDX = NBANDS[BIW-1:0];
    wire [BF-1:0]           b1;                           // band 1: the next record offered (none: 0)
    generate
        if (NBANDS > 1) begin : g_b1
            assign b1 = s_band[BF +: BF];
        end else begin : g_b1_none
            assign b1 = {BF{1'b0}};
        end
    endgenerate
    wire                    b1_has = b1[BF-1];
    wire [15:0]             b1_min = b1[BF-3 -: 16];
    wire                    nb_has_nxt = nb_has || take;
    wire [15:0]             nb_min_nxt = take ? r_min : nb_min;
    always @(posedge clk) begin
        if (rst) begin
            snap_v <= 1'b0; fnum <= 32'd0; rec_drop <= 1'b0; ridx <= 0; s_last <= 1'b0; nb_has <= 1'b0;
            take <= 1'b0;
        end else begin
            rec_drop <= c_eof && snap_v;
            if (c_eof) fnum <= fnum + 1'b1;
            if (c_eof && !snap_v) begin
                snap_v <= 1'b1; ridx <= 0; s_last <= 1'b0; nb_has <= 1'b0;
                take <= bands_now[BF-1];
            end else if (rec_push) begin
                if (s_last) begin
                    snap_v <= 1'b0;
                end else begin
                    ridx <= ridx + 1'b1;
                    s_last <= ridx == LAST_IDX - 1'b1;
                    take <= b1_has && (!nb_has_nxt || b1_min < nb_min_nxt);
                    if (take) begin
                        nb_has <= 1'b1; nb_min <= r_min; nb_idx <= {{(16-BIW){1'b0}}, ridx};
                    end
                end
            end
        end
        if (c_eof && !snap_v) begin
            s_band <= bands_now; s_tot <= tot; s_qv <= qh && qz != 16'd0; s_qd <= qd; s_qz <= qz;
            s_fnum <= fnum;
        end else if (rec_push) begin
            s_band <= s_band >> BF;
        end
    end

    reg [127:0] rec;
    always @(*) begin
        rec = 128'd0;
        if (s_last) begin
            rec[SBM_REC_KIND_LO +: SBM_REC_KIND_W] = SBM_REC_KIND_FRAME[SBM_REC_KIND_W-1:0];
            rec[SBM_REC_FRAME_LO +: SBM_REC_FRAME_W] = s_fnum;
            rec[SBM_REC_COUNTED_LO +: SBM_REC_COUNTED_W] = {{(32-CNT_W){1'b0}}, s_tot};
            rec[SBM_REC_NEAREST_LO +: SBM_REC_NEAREST_W] = nb_has ? nb_idx : 16'hFFFF;
            rec[SBM_REC_QDISP_LO +: SBM_REC_QDISP_W] = s_qd;
            rec[SBM_REC_QDEPTH_LO +: SBM_REC_QDEPTH_W] = s_qz;
            rec[SBM_REC_QVALID_LO] = s_qv;
        end else begin
            rec[SBM_REC_KIND_LO +: SBM_REC_KIND_W] = SBM_REC_KIND_BAND[SBM_REC_KIND_W-1:0];
            rec[SBM_REC_MIN_LO +: SBM_REC_MIN_W] = r_has ? r_min : 16'd0;
            rec[SBM_REC_X_LO +: SBM_REC_X_W] = r_has ? {{(16-DIM_W){1'b0}}, r_x} : 16'hFFFF;
            rec[SBM_REC_Y_LO +: SBM_REC_Y_W] = r_has ? {{(16-DIM_W){1'b0}}, r_y} : 16'hFFFF;
            rec[SBM_REC_NEAR_LO +: SBM_REC_NEAR_W] = {{(32-CNT_W){1'b0}}, r_cnt};
            rec[SBM_REC_BLOCKED_LO] = r_blk;
            rec[SBM_REC_HAS_LO] = r_has;
            rec[SBM_REC_BAND_LO +: SBM_REC_BAND_W] = {{(16-BIW){1'b0}}, ridx};
        end
    end

    sbm_skid #(.W(129)) u_rec (
        .clk(clk), .rst(rst),
        .s_data({s_last, rec}), .s_valid(snap_v), .s_ready(rs_ready),
        .m_data({r_tlast, r_tdata}), .m_valid(r_tvalid), .m_ready(r_tready)
`ifdef SBM_FORMAL_PORTS
        , .f_skid_valid(), .f_skid_data(), .f_valid_ce(), .f_rdy()
`endif
    );

    assign busy = i_tvalid || m_tvalid || a_v || b_v || c_eof || snap_v || r_tvalid;
endmodule
`default_nettype wire
