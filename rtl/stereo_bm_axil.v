// stereo_bm_axil: stereo_bm_core with an AXI4-Lite register interface for its settings and status, and a
// frame interrupt: the drop-in IP top. The video streams pass through unchanged.
//
// Registers (the map is rtl/stereo_bm_regs.toml; rtl/stereo_bm_regs.vh holds its offsets and fields, and
// the README its table): identification and build parameters (read only), the run-time settings (read and
// write, with WSTRB per byte; they drive the core's cfg_* ports directly, so, as with the ports, a frame
// uses the values of two clocks before its first beat is accepted: a setting written during a frame takes
// effect at the next one), STATUS.BUSY, the sticky FAULTS (write 1 to clear a bit), IRQ_ENABLE and
// IRQ_STATUS (write 1 to clear), the count of completed output frames and the last one's size and beats,
// the obstacle settings (NEAR, MIN_PIXELS, ROI_X, ROI_Y, QUERY: the core's cfg_near .. cfg_query_y) and the
// last frame's obstacle records (OBS_*: the frame record's fields, and the band that OBS_BAND_SEL selects).
// Obstacle records: the record stream m_rec_* passes through; this module watches its transfers and keeps
// the band records of the frame in progress, then, at the frame record, latches them and the frame record
// into the OBS_* registers at once (so that a read never mixes two frames) and sets IRQ_STATUS.RECORDS.
// A CPU without a stream reader ties m_rec_tready high and reads the registers.
// An address no register has reads 0 and ignores writes; a write to a read-only register is ignored; both
// answer OKAY.
// Faults: FAULTS gathers the core's sticky status_err in every clock. Writing 1 to a FAULTS bit clears it
// here and, one clock later, clears the core's flags (err_clear, registered) so that the bit can be set
// again by the next fault of its kind; the other bits stay set in FAULTS. A fault in the two clocks of
// that clearing (the FAULTS write and the one after) is not recorded.
// Interrupt: irq = any IRQ_STATUS bit whose IRQ_ENABLE bit is set, registered; IRQ_STATUS.FRAME is set in the
// clock after a frame's last output beat (m_axis_teof) is transferred, IRQ_STATUS.FAULT when a fault bit is set.
// AXI4-Lite: one write and one read in flight. A write waits for both its address and its data (AWREADY and
// WREADY rise together, in the clock after both are valid), is written in that handshake clock and answers
// (BVALID) in the next; a read's ARREADY rises in the clock after ARVALID and RVALID in the next. Latency:
// three clocks from valid to the response. All outputs are registered.
`default_nettype none
module stereo_bm_axil #(
    parameter integer MAX_WIDTH  = 640,   // the core's parameters (rtl/stereo_bm_core.v)
    parameter integer NDISP      = 64,
    parameter integer BLOCK      = 9,
    parameter integer PREFILTER  = 1,
    parameter integer PREFILTER_SIZE = 9,
    parameter integer SUBPIXEL   = 1,
    parameter integer FIFO_DEPTH = 32,
    parameter integer FLUSH_WAIT = 16,
    parameter integer INCREMENTAL = 1,
    parameter integer NBANDS     = 8,
    parameter integer MIN_DISP_MAX = 0,
    parameter integer MIN_DISP_MIN = 0,
    parameter integer LR_CHECK   = 0
) (
    input  wire        clk,
    input  wire        rst,
    // AXI4-Lite slave
    input  wire [11:0] s_axil_awaddr,
    input  wire [2:0]  s_axil_awprot,
    input  wire        s_axil_awvalid,
    output reg         s_axil_awready,
    input  wire [31:0] s_axil_wdata,
    input  wire [3:0]  s_axil_wstrb,
    input  wire        s_axil_wvalid,
    output reg         s_axil_wready,
    output wire [1:0]  s_axil_bresp,
    output reg         s_axil_bvalid,
    input  wire        s_axil_bready,
    input  wire [11:0] s_axil_araddr,
    input  wire [2:0]  s_axil_arprot,
    input  wire        s_axil_arvalid,
    output reg         s_axil_arready,
    output reg  [31:0] s_axil_rdata,
    output wire [1:0]  s_axil_rresp,
    output reg         s_axil_rvalid,
    input  wire        s_axil_rready,
    // video, as stereo_bm_core's
    input  wire [15:0] s_axis_tdata,
    input  wire        s_axis_tvalid,
    output wire        s_axis_tready,
    input  wire        s_axis_tuser,
    input  wire        s_axis_tlast,
    output wire [31:0] m_axis_tdata,
    output wire        m_axis_tvalid,
    input  wire        m_axis_tready,
    output wire        m_axis_tuser,
    output wire        m_axis_tlast,
    output wire        m_axis_teof,
    output wire        m_axis_tnear,
    output wire [127:0] m_rec_tdata,
    output wire        m_rec_tvalid,
    input  wire        m_rec_tready,
    output wire        m_rec_tlast,
    output reg         irq
);
`include "stereo_bm_regs.vh"
`include "sbm_pipeline.vh"
    localparam integer DIM_W = 12;
    localparam [15:0] MAGIC = 16'h5342;
    localparam integer PF_SIZE = (PREFILTER == 2) ? PREFILTER_SIZE : 0;   // BUILD.PREFILTER_SIZE
    localparam integer MIN_DISP_NEG = -MIN_DISP_MIN;                        // BUILD_WIDTH.MIN_DISP_NEG

    // ---- the settings
    reg [31:0] r_width, r_height, r_cap, r_texture, r_uniq, r_fb, r_mind, r_lr, r_irq_en;
    reg [31:0] r_near, r_minpix, r_roi_x, r_roi_y, r_query, r_band_sel;
    wire       rec_drop;
    wire [4:0] status_err;
    wire       busy;
    reg        err_clear;
    reg  [4:0] clear_r;                 // the FAULTS bits written 1 in the clock before (err_clear's clock)
    wire       teof_beat = m_axis_tvalid && m_axis_tready && m_axis_teof;

    stereo_bm_core #(.MAX_WIDTH(MAX_WIDTH), .NDISP(NDISP), .BLOCK(BLOCK), .PREFILTER(PREFILTER),
                     .PREFILTER_SIZE(PREFILTER_SIZE), .SUBPIXEL(SUBPIXEL), .DIM_W(DIM_W), .FIFO_DEPTH(FIFO_DEPTH), .FLUSH_WAIT(FLUSH_WAIT),
                     .INCREMENTAL(INCREMENTAL), .NBANDS(NBANDS), .MIN_DISP_MAX(MIN_DISP_MAX),
                     .MIN_DISP_MIN(MIN_DISP_MIN), .LR_CHECK(LR_CHECK)) u_core (
        .clk(clk), .rst(rst),
        .s_axis_tdata(s_axis_tdata), .s_axis_tvalid(s_axis_tvalid), .s_axis_tready(s_axis_tready),
        .s_axis_tuser(s_axis_tuser), .s_axis_tlast(s_axis_tlast),
        .m_axis_tdata(m_axis_tdata), .m_axis_tvalid(m_axis_tvalid), .m_axis_tready(m_axis_tready),
        .m_axis_tuser(m_axis_tuser), .m_axis_tlast(m_axis_tlast), .m_axis_teof(m_axis_teof),
        .m_axis_tnear(m_axis_tnear),
        .m_rec_tdata(m_rec_tdata), .m_rec_tvalid(m_rec_tvalid), .m_rec_tready(m_rec_tready),
        .m_rec_tlast(m_rec_tlast),
        .cfg_near(r_near[SBM_REG_NEAR_VALUE_LSB +: SBM_REG_NEAR_VALUE_W]),
        .cfg_min_pixels(r_minpix[SBM_REG_MIN_PIXELS_VALUE_LSB +: SBM_REG_MIN_PIXELS_VALUE_W]),
        .cfg_roi_x0(r_roi_x[SBM_REG_ROI_X_X0_LSB +: DIM_W]), .cfg_roi_x1(r_roi_x[SBM_REG_ROI_X_X1_LSB +: DIM_W]),
        .cfg_roi_y0(r_roi_y[SBM_REG_ROI_Y_Y0_LSB +: DIM_W]), .cfg_roi_y1(r_roi_y[SBM_REG_ROI_Y_Y1_LSB +: DIM_W]),
        .cfg_query_x(r_query[SBM_REG_QUERY_X_LSB +: DIM_W]), .cfg_query_y(r_query[SBM_REG_QUERY_Y_LSB +: DIM_W]),
        .rec_drop(rec_drop),
        .cfg_width(r_width[SBM_REG_WIDTH_VALUE_LSB +: DIM_W]), .cfg_height(r_height[SBM_REG_HEIGHT_VALUE_LSB +: DIM_W]),
        .cfg_cap(r_cap[SBM_REG_CAP_VALUE_LSB +: SBM_REG_CAP_VALUE_W]),
        .cfg_texture(r_texture[SBM_REG_TEXTURE_VALUE_LSB +: SBM_REG_TEXTURE_VALUE_W]),
        .cfg_uniqueness(r_uniq[SBM_REG_UNIQUENESS_VALUE_LSB +: SBM_REG_UNIQUENESS_VALUE_W]),
        .cfg_min_disp(r_mind[SBM_REG_MIN_DISP_VALUE_LSB +: SBM_REG_MIN_DISP_VALUE_W]),
        .cfg_lr_on(r_lr[SBM_REG_LR_CHECK_ON_LSB]),
        .cfg_lr_max(r_lr[SBM_REG_LR_CHECK_MAX_DIFF_LSB +: SBM_REG_LR_CHECK_MAX_DIFF_W]),
        .cfg_fb(r_fb[SBM_REG_FB_VALUE_LSB +: SBM_REG_FB_VALUE_W]),
        .err_clear(err_clear), .status_err(status_err), .busy(busy));

    // ---- the output frames: count, size and beats of the last one
    reg [31:0] frames, beats, last_beats;
    reg [11:0] lines, first_w, last_w, last_h;
    wire       out_beat = m_axis_tvalid && m_axis_tready;
    wire [31:0] beats_nxt = (m_axis_tuser ? 32'd0 : beats) + 32'd1;           // including this beat
    wire [11:0] lines_pre = m_axis_tuser ? 12'd0 : lines;                     // lines before this beat
    wire [11:0] lines_nxt = lines_pre + {11'd0, m_axis_tlast};
    always @(posedge clk) begin
        if (rst) begin
            frames <= 0; beats <= 0; last_beats <= 0; lines <= 0; first_w <= 0; last_w <= 0; last_h <= 0;
        end else if (out_beat) begin
            beats <= beats_nxt;
            lines <= lines_nxt;
            if (m_axis_tlast && lines_pre == 12'd0) first_w <= beats_nxt[11:0];
            if (m_axis_teof) begin
                frames <= frames + 1'b1;
                last_beats <= beats_nxt;
                last_h <= lines_nxt;
                last_w <= (lines_pre == 12'd0) ? beats_nxt[11:0] : first_w;
            end
        end
    end

    // ---- the obstacle records: the frame in progress (p_*), then the latched frame (o_*)
    localparam integer BSW = SBM_REG_OBS_BAND_SEL_BAND_W;
    wire        rec_beat = m_rec_tvalid && m_rec_tready;
    wire        rec_band = m_rec_tdata[SBM_REC_KIND_LO +: SBM_REC_KIND_W] == SBM_REC_KIND_BAND[SBM_REC_KIND_W-1:0];
    wire [BSW-1:0] rec_idx = m_rec_tdata[SBM_REC_BAND_LO +: BSW] & {BSW{rec_band}};   // band records only
    localparam integer BREC = 82;        // a band's fields: NEAR (32), Y, X, MIN (16 each), BLOCKED, HAS
    wire [BREC-1:0] rec_fields = m_rec_tdata[BREC-1:0];
    reg  [NBANDS*BREC-1:0] p_band, o_band;
    reg  [31:0] o_frame, o_counted, dropped;
    reg  [15:0] o_nearest, o_qdisp, o_qdepth;
    reg         o_qvalid, rec_done;
    genvar bi;
    generate
        for (bi = 0; bi < NBANDS; bi = bi + 1) begin : g_rec
            always @(posedge clk)
                if (rec_beat && rec_band && rec_idx == bi[BSW-1:0]) p_band[bi * BREC +: BREC] <= rec_fields;
        end
    endgenerate
    always @(posedge clk) begin
        if (rst) begin
            o_band <= 0; o_frame <= 0; o_counted <= 0; o_nearest <= 16'hFFFF; o_qdisp <= 0; o_qdepth <= 0;
            o_qvalid <= 1'b0; rec_done <= 1'b0; dropped <= 0;
        end else begin
            rec_done <= rec_beat && !rec_band;
            if (rec_beat && !rec_band) begin
                o_band    <= p_band;
                o_frame   <= m_rec_tdata[SBM_REC_FRAME_LO +: SBM_REC_FRAME_W];
                o_counted <= m_rec_tdata[SBM_REC_COUNTED_LO +: SBM_REC_COUNTED_W];
                o_nearest <= m_rec_tdata[SBM_REC_NEAREST_LO +: SBM_REC_NEAREST_W];
                o_qdisp   <= m_rec_tdata[SBM_REC_QDISP_LO +: SBM_REC_QDISP_W];
                o_qdepth  <= m_rec_tdata[SBM_REC_QDEPTH_LO +: SBM_REC_QDEPTH_W];
                o_qvalid  <= m_rec_tdata[SBM_REC_QVALID_LO];
            end
            if (rec_drop) dropped <= dropped + 1'b1;
        end
    end
    // the selected band of the latched frame, registered (so the read-data multiplexer starts from flip-flops,
    // not from the band select's NBANDS-way multiplexer): it follows OBS_BAND_SEL one clock late, before a read
    // after the write's response can sample it, and the latched records one clock late, before IRQ_STATUS's
    // RECORDS cause rises (two clocks after the latch)
    reg [BREC-1:0] o_sel_n, o_sel;
    integer si;
    always @(*) begin
        o_sel_n = {BREC{1'b0}};
        for (si = 0; si < NBANDS; si = si + 1)
            if (r_band_sel[BSW-1:0] == si[BSW-1:0]) o_sel_n = o_band[si * BREC +: BREC];
    end
    always @(posedge clk) o_sel <= o_sel_n;

    // ---- AXI4-Lite writes: wr accepts (AWREADY, WREADY in the next clock), we is the handshake clock, in
    // which the register is written (address and data are held while valid), BVALID follows it
    wire        wr = s_axil_awvalid && s_axil_wvalid && !s_axil_bvalid && !s_axil_awready;
    wire        we = s_axil_awready;
    wire [11:0] waddr = {s_axil_awaddr[11:2], 2'b00};
    // The write address is decoded in the accepting clock (wr; AXI holds the address until the handshake) and
    // registered, so the handshake clock's writes and clears start from these flip-flops, not from the
    // address compare.
    localparam integer NWS = 17;
    localparam integer WS_WIDTH = 0, WS_HEIGHT = 1, WS_CAP = 2, WS_TEXTURE = 3, WS_UNIQUENESS = 4, WS_FB = 5, WS_IRQ_ENABLE = 6, WS_NEAR = 7, WS_MIN_PIXELS = 8, WS_ROI_X = 9, WS_ROI_Y = 10, WS_QUERY = 11, WS_OBS_BAND_SEL = 12, WS_FAULTS = 13, WS_IRQ_STATUS = 14, WS_MIN_DISP = 15, WS_LR = 16;
    reg [NWS-1:0] ws;
    always @(posedge clk) begin
        ws[WS_WIDTH] <= waddr == SBM_REG_WIDTH;
        ws[WS_HEIGHT] <= waddr == SBM_REG_HEIGHT;
        ws[WS_CAP] <= waddr == SBM_REG_CAP;
        ws[WS_TEXTURE] <= waddr == SBM_REG_TEXTURE;
        ws[WS_UNIQUENESS] <= waddr == SBM_REG_UNIQUENESS;
        ws[WS_FB] <= waddr == SBM_REG_FB;
        ws[WS_IRQ_ENABLE] <= waddr == SBM_REG_IRQ_ENABLE;
        ws[WS_NEAR] <= waddr == SBM_REG_NEAR;
        ws[WS_MIN_PIXELS] <= waddr == SBM_REG_MIN_PIXELS;
        ws[WS_ROI_X] <= waddr == SBM_REG_ROI_X;
        ws[WS_ROI_Y] <= waddr == SBM_REG_ROI_Y;
        ws[WS_QUERY] <= waddr == SBM_REG_QUERY;
        ws[WS_OBS_BAND_SEL] <= waddr == SBM_REG_OBS_BAND_SEL;
        ws[WS_FAULTS] <= waddr == SBM_REG_FAULTS;
        ws[WS_IRQ_STATUS] <= waddr == SBM_REG_IRQ_STATUS;
        ws[WS_MIN_DISP] <= waddr == SBM_REG_MIN_DISP;
        ws[WS_LR] <= waddr == SBM_REG_LR_CHECK;
    end
    function [31:0] merge(input [31:0] old, input [31:0] data, input [3:0] strb, input [31:0] reset_mask);
        integer b;
        begin
            for (b = 0; b < 4; b = b + 1) merge[8 * b +: 8] = strb[b] ? data[8 * b +: 8] : old[8 * b +: 8];
            merge = merge & reset_mask;
        end
    endfunction
    // the writable bits of each register: its fields
    localparam [31:0] M_WIDTH = ((1 << SBM_REG_WIDTH_VALUE_W) - 1) << SBM_REG_WIDTH_VALUE_LSB;
    localparam [31:0] M_HEIGHT = ((1 << SBM_REG_HEIGHT_VALUE_W) - 1) << SBM_REG_HEIGHT_VALUE_LSB;
    localparam [31:0] M_CAP = ((1 << SBM_REG_CAP_VALUE_W) - 1) << SBM_REG_CAP_VALUE_LSB;
    localparam [31:0] M_TEXTURE = ((1 << SBM_REG_TEXTURE_VALUE_W) - 1) << SBM_REG_TEXTURE_VALUE_LSB;
    localparam [31:0] M_UNIQ = ((1 << SBM_REG_UNIQUENESS_VALUE_W) - 1) << SBM_REG_UNIQUENESS_VALUE_LSB;
    localparam [31:0] M_FB = ((1 << SBM_REG_FB_VALUE_W) - 1) << SBM_REG_FB_VALUE_LSB;
    localparam [31:0] M_MIND = ((1 << SBM_REG_MIN_DISP_VALUE_W) - 1) << SBM_REG_MIN_DISP_VALUE_LSB;
    localparam [31:0] M_LR = (((1 << SBM_REG_LR_CHECK_MAX_DIFF_W) - 1) << SBM_REG_LR_CHECK_MAX_DIFF_LSB)
                           | (1 << SBM_REG_LR_CHECK_ON_LSB);
    localparam [31:0] M_IRQ = (1 << SBM_REG_IRQ_ENABLE_FRAME_LSB) | (1 << SBM_REG_IRQ_ENABLE_FAULT_LSB)
                            | (1 << SBM_REG_IRQ_ENABLE_RECORDS_LSB);
    localparam [31:0] M_NEAR = ((1 << SBM_REG_NEAR_VALUE_W) - 1) << SBM_REG_NEAR_VALUE_LSB;
    localparam [31:0] M_MINPIX = ((1 << SBM_REG_MIN_PIXELS_VALUE_W) - 1) << SBM_REG_MIN_PIXELS_VALUE_LSB;
    localparam [31:0] M_ROI_X = (((1 << SBM_REG_ROI_X_X0_W) - 1) << SBM_REG_ROI_X_X0_LSB)
                              | (((1 << SBM_REG_ROI_X_X1_W) - 1) << SBM_REG_ROI_X_X1_LSB);
    localparam [31:0] M_ROI_Y = (((1 << SBM_REG_ROI_Y_Y0_W) - 1) << SBM_REG_ROI_Y_Y0_LSB)
                              | (((1 << SBM_REG_ROI_Y_Y1_W) - 1) << SBM_REG_ROI_Y_Y1_LSB);
    localparam [31:0] M_QUERY = (((1 << SBM_REG_QUERY_X_W) - 1) << SBM_REG_QUERY_X_LSB)
                              | (((1 << SBM_REG_QUERY_Y_W) - 1) << SBM_REG_QUERY_Y_LSB);
    localparam [31:0] M_BAND_SEL = ((1 << SBM_REG_OBS_BAND_SEL_BAND_W) - 1) << SBM_REG_OBS_BAND_SEL_BAND_LSB;

    // ---- faults and interrupt causes (w1c)
    reg  [4:0] faults;
    reg  [2:0] irq_status;
    wire [31:0] wmask = {{8{s_axil_wstrb[3]}}, {8{s_axil_wstrb[2]}}, {8{s_axil_wstrb[1]}}, {8{s_axil_wstrb[0]}}};
    wire [31:0] w1c = s_axil_wdata & wmask;
    wire [4:0] fault_clear = (we && ws[WS_FAULTS]) ? w1c[SBM_REG_FAULTS_CFG_LSB +: 5] : 5'd0;
    wire [2:0] irq_clear = (we && ws[WS_IRQ_STATUS]) ?
                           {w1c[SBM_REG_IRQ_STATUS_RECORDS_LSB], w1c[SBM_REG_IRQ_STATUS_FAULT_LSB],
                            w1c[SBM_REG_IRQ_STATUS_FRAME_LSB]} : 3'd0;
    reg        frame_done;
    always @(posedge clk) begin
        if (rst) begin
            faults <= 0; irq_status <= 0; frame_done <= 1'b0; irq <= 1'b0; err_clear <= 1'b0; clear_r <= 0;
        end else begin
            frame_done <= teof_beat;
            // the core's flags still hold a cleared bit until err_clear (the next clock) has acted
            faults <= (faults | status_err) & ~(fault_clear | clear_r);
            clear_r <= fault_clear;
            err_clear <= |fault_clear;
            irq_status <= (irq_status & ~irq_clear)
                        | {rec_done, |(status_err & ~faults & ~(fault_clear | clear_r)), frame_done};
            irq <= |(irq_status & {r_irq_en[SBM_REG_IRQ_ENABLE_RECORDS_LSB], r_irq_en[SBM_REG_IRQ_ENABLE_FAULT_LSB],
                                   r_irq_en[SBM_REG_IRQ_ENABLE_FRAME_LSB]});
        end
    end

    always @(posedge clk) begin
        if (rst) begin
            s_axil_awready <= 1'b0; s_axil_wready <= 1'b0; s_axil_bvalid <= 1'b0;
            r_width <= SBM_REG_WIDTH_RESET; r_height <= SBM_REG_HEIGHT_RESET; r_cap <= SBM_REG_CAP_RESET;
            r_texture <= SBM_REG_TEXTURE_RESET; r_uniq <= SBM_REG_UNIQUENESS_RESET; r_fb <= SBM_REG_FB_RESET;
            r_mind <= SBM_REG_MIN_DISP_RESET;
            r_lr <= SBM_REG_LR_CHECK_RESET;
            r_irq_en <= SBM_REG_IRQ_ENABLE_RESET;
            r_near <= SBM_REG_NEAR_RESET; r_minpix <= SBM_REG_MIN_PIXELS_RESET; r_roi_x <= SBM_REG_ROI_X_RESET;
            r_roi_y <= SBM_REG_ROI_Y_RESET; r_query <= SBM_REG_QUERY_RESET; r_band_sel <= SBM_REG_OBS_BAND_SEL_RESET;
        end else begin
            s_axil_awready <= wr;
            s_axil_wready  <= wr;
            if (we) s_axil_bvalid <= 1'b1;
            else if (s_axil_bready) s_axil_bvalid <= 1'b0;
            if (we) begin
                if (ws[WS_WIDTH]) r_width   <= merge(r_width, s_axil_wdata, s_axil_wstrb, M_WIDTH);
                if (ws[WS_HEIGHT]) r_height  <= merge(r_height, s_axil_wdata, s_axil_wstrb, M_HEIGHT);
                if (ws[WS_CAP]) r_cap     <= merge(r_cap, s_axil_wdata, s_axil_wstrb, M_CAP);
                if (ws[WS_TEXTURE]) r_texture <= merge(r_texture, s_axil_wdata, s_axil_wstrb, M_TEXTURE);
                if (ws[WS_UNIQUENESS]) r_uniq    <= merge(r_uniq, s_axil_wdata, s_axil_wstrb, M_UNIQ);
                if (ws[WS_FB]) r_fb      <= merge(r_fb, s_axil_wdata, s_axil_wstrb, M_FB);
                if (ws[WS_MIN_DISP]) r_mind  <= merge(r_mind, s_axil_wdata, s_axil_wstrb, M_MIND);
                if (ws[WS_LR])       r_lr    <= merge(r_lr, s_axil_wdata, s_axil_wstrb, M_LR);
                if (ws[WS_IRQ_ENABLE]) r_irq_en  <= merge(r_irq_en, s_axil_wdata, s_axil_wstrb, M_IRQ);
                if (ws[WS_NEAR]) r_near    <= merge(r_near, s_axil_wdata, s_axil_wstrb, M_NEAR);
                if (ws[WS_MIN_PIXELS]) r_minpix  <= merge(r_minpix, s_axil_wdata, s_axil_wstrb, M_MINPIX);
                if (ws[WS_ROI_X]) r_roi_x   <= merge(r_roi_x, s_axil_wdata, s_axil_wstrb, M_ROI_X);
                if (ws[WS_ROI_Y]) r_roi_y   <= merge(r_roi_y, s_axil_wdata, s_axil_wstrb, M_ROI_Y);
                if (ws[WS_QUERY]) r_query   <= merge(r_query, s_axil_wdata, s_axil_wstrb, M_QUERY);
                if (ws[WS_OBS_BAND_SEL]) r_band_sel <= merge(r_band_sel, s_axil_wdata, s_axil_wstrb, M_BAND_SEL);
            end
        end
    end
    assign s_axil_bresp = 2'b00;

    // ---- AXI4-Lite reads: rd accepts (ARREADY in the next clock, the handshake), RVALID follows it. The read
    // address is registered in the accepting clock (AXI holds it until the handshake), so the read-data
    // multiplexer of the handshake clock starts from flip-flops beside it, not from the address's route.
    wire        rd = s_axil_arvalid && !s_axil_rvalid && !s_axil_arready;
    reg  [11:0] raddr;
    always @(posedge clk) if (rd) raddr <= {s_axil_araddr[11:2], 2'b00};
    reg  [31:0] rvalue;
    always @(*) begin
        rvalue = 32'd0;
        case (raddr)
            SBM_REG_ID: rvalue = {MAGIC, SBM_REG_VERSION_MAJOR, SBM_REG_VERSION_MINOR};
            SBM_REG_BUILD: begin
                rvalue[SBM_REG_BUILD_NDISP_LSB +: SBM_REG_BUILD_NDISP_W] = NDISP[SBM_REG_BUILD_NDISP_W-1:0];
                rvalue[SBM_REG_BUILD_BLOCK_LSB +: SBM_REG_BUILD_BLOCK_W] = BLOCK[SBM_REG_BUILD_BLOCK_W-1:0];
                rvalue[SBM_REG_BUILD_PREFILTER_LSB] = PREFILTER != 0;
                rvalue[SBM_REG_BUILD_SUBPIXEL_LSB] = SUBPIXEL != 0;
                rvalue[SBM_REG_BUILD_INCREMENTAL_LSB] = INCREMENTAL != 0;
                rvalue[SBM_REG_BUILD_NBANDS_LSB +: SBM_REG_BUILD_NBANDS_W] = NBANDS[SBM_REG_BUILD_NBANDS_W-1:0];
                rvalue[SBM_REG_BUILD_PREFILTER_SIZE_LSB +: SBM_REG_BUILD_PREFILTER_SIZE_W] =
                    PF_SIZE[SBM_REG_BUILD_PREFILTER_SIZE_W-1:0];
                rvalue[SBM_REG_BUILD_LR_CHECK_LSB] = LR_CHECK != 0;
            end
            SBM_REG_BUILD_WIDTH: begin
                rvalue[SBM_REG_BUILD_WIDTH_MAX_WIDTH_LSB +: SBM_REG_BUILD_WIDTH_MAX_WIDTH_W] =
                    MAX_WIDTH[SBM_REG_BUILD_WIDTH_MAX_WIDTH_W-1:0];
                rvalue[SBM_REG_BUILD_WIDTH_MIN_DISP_MAX_LSB +: SBM_REG_BUILD_WIDTH_MIN_DISP_MAX_W] =
                    MIN_DISP_MAX[SBM_REG_BUILD_WIDTH_MIN_DISP_MAX_W-1:0];
                rvalue[SBM_REG_BUILD_WIDTH_MIN_DISP_NEG_LSB +: SBM_REG_BUILD_WIDTH_MIN_DISP_NEG_W] =
                    MIN_DISP_NEG[SBM_REG_BUILD_WIDTH_MIN_DISP_NEG_W-1:0];
            end
            SBM_REG_WIDTH:      rvalue = r_width;
            SBM_REG_HEIGHT:     rvalue = r_height;
            SBM_REG_CAP:        rvalue = r_cap;
            SBM_REG_TEXTURE:    rvalue = r_texture;
            SBM_REG_UNIQUENESS: rvalue = r_uniq;
            SBM_REG_MIN_DISP: rvalue = r_mind;
            SBM_REG_LR_CHECK: rvalue = r_lr;
            SBM_REG_FB:         rvalue = r_fb;
            SBM_REG_STATUS:     rvalue[SBM_REG_STATUS_BUSY_LSB] = busy;
            SBM_REG_FAULTS:     rvalue[SBM_REG_FAULTS_CFG_LSB +: 5] = faults;
            SBM_REG_IRQ_ENABLE: rvalue = r_irq_en;
            SBM_REG_IRQ_STATUS: begin
                rvalue[SBM_REG_IRQ_STATUS_FRAME_LSB] = irq_status[0];
                rvalue[SBM_REG_IRQ_STATUS_FAULT_LSB] = irq_status[1];
                rvalue[SBM_REG_IRQ_STATUS_RECORDS_LSB] = irq_status[2];
            end
            SBM_REG_NEAR:       rvalue = r_near;
            SBM_REG_MIN_PIXELS: rvalue = r_minpix;
            SBM_REG_ROI_X:      rvalue = r_roi_x;
            SBM_REG_ROI_Y:      rvalue = r_roi_y;
            SBM_REG_QUERY:      rvalue = r_query;
            SBM_REG_OBS_BAND_SEL: rvalue = r_band_sel;
            SBM_REG_OBS_FRAME:  rvalue = o_frame;
            SBM_REG_OBS_COUNTED: rvalue = o_counted;
            SBM_REG_OBS_DROPPED: rvalue = dropped;
            SBM_REG_OBS_SUMMARY: begin
                rvalue[SBM_REG_OBS_SUMMARY_NEAREST_LSB +: SBM_REG_OBS_SUMMARY_NEAREST_W] = o_nearest;
                rvalue[SBM_REG_OBS_SUMMARY_QUERY_VALID_LSB] = o_qvalid;
            end
            SBM_REG_OBS_QUERY: begin
                rvalue[SBM_REG_OBS_QUERY_DISPARITY_LSB +: SBM_REG_OBS_QUERY_DISPARITY_W] = o_qdisp;
                rvalue[SBM_REG_OBS_QUERY_DEPTH_LSB +: SBM_REG_OBS_QUERY_DEPTH_W] = o_qdepth;
            end
            SBM_REG_OBS_BAND: begin
                rvalue[SBM_REG_OBS_BAND_MIN_DEPTH_LSB +: SBM_REG_OBS_BAND_MIN_DEPTH_W] = o_sel[SBM_REC_MIN_LO +: SBM_REC_MIN_W];
                rvalue[SBM_REG_OBS_BAND_HAS_LSB] = o_sel[SBM_REC_HAS_LO];
                rvalue[SBM_REG_OBS_BAND_BLOCKED_LSB] = o_sel[SBM_REC_BLOCKED_LO];
            end
            SBM_REG_OBS_BAND_POS: begin
                rvalue[SBM_REG_OBS_BAND_POS_X_LSB +: SBM_REG_OBS_BAND_POS_X_W] = o_sel[SBM_REC_X_LO +: SBM_REC_X_W];
                rvalue[SBM_REG_OBS_BAND_POS_Y_LSB +: SBM_REG_OBS_BAND_POS_Y_W] = o_sel[SBM_REC_Y_LO +: SBM_REC_Y_W];
            end
            SBM_REG_OBS_BAND_NEAR: rvalue = o_sel[SBM_REC_NEAR_LO +: SBM_REC_NEAR_W];
            SBM_REG_FRAME_COUNT: rvalue = frames;
            SBM_REG_LAST_SIZE: begin
                rvalue[SBM_REG_LAST_SIZE_WIDTH_LSB +: SBM_REG_LAST_SIZE_WIDTH_W] = last_w;
                rvalue[SBM_REG_LAST_SIZE_HEIGHT_LSB +: SBM_REG_LAST_SIZE_HEIGHT_W] = last_h;
            end
            SBM_REG_LAST_PIXELS: rvalue = last_beats;
            default: rvalue = 32'd0;
        endcase
    end
    always @(posedge clk) begin
        if (rst) begin
            s_axil_arready <= 1'b0; s_axil_rvalid <= 1'b0; s_axil_rdata <= 32'd0;
        end else begin
            s_axil_arready <= rd;
            if (s_axil_arready) begin
                s_axil_rvalid <= 1'b1;
                s_axil_rdata <= rvalue;
            end else if (s_axil_rready) s_axil_rvalid <= 1'b0;
        end
    end
    assign s_axil_rresp = 2'b00;

    /* verilator lint_off UNUSEDSIGNAL */
    wire unused = &{1'b0, s_axil_awprot, s_axil_arprot, s_axil_awaddr[1:0], s_axil_araddr[1:0],
                    m_rec_tdata[127:BREC], m_rec_tlast};
    /* verilator lint_on UNUSEDSIGNAL */
endmodule
`default_nettype wire
