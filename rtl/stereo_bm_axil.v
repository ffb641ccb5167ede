// stereo_bm_axil: stereo_bm_core with an AXI4-Lite register interface for its settings and status, and a
// frame interrupt: the drop-in IP top. The video streams pass through unchanged.
//
// Registers (the map is rtl/stereo_bm_regs.toml; rtl/stereo_bm_regs.vh holds its offsets and fields, and
// the README its table): identification and build parameters (read only), the run-time settings (read and
// write, with WSTRB per byte; they drive the core's cfg_* ports directly, so, as with the ports, a frame
// uses the values of the clock before its first beat is accepted: a setting written during a frame takes
// effect at the next one), STATUS.BUSY, the sticky FAULTS (write 1 to clear a bit), IRQ_ENABLE and
// IRQ_STATUS (write 1 to clear), the count of completed output frames and the last one's size and beats.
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
    parameter integer SUBPIXEL   = 1,
    parameter integer FIFO_DEPTH = 32,
    parameter integer FLUSH_WAIT = 16,
    parameter integer INCREMENTAL = 1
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
    output reg         irq
);
`include "stereo_bm_regs.vh"
    localparam integer DIM_W = 12;
    localparam [15:0] MAGIC = 16'h5342;

    // ---- the settings
    reg [31:0] r_width, r_height, r_cap, r_texture, r_uniq, r_fb, r_irq_en;
    wire [4:0] status_err;
    wire       busy;
    reg        err_clear;
    reg  [4:0] clear_r;                 // the FAULTS bits written 1 in the clock before (err_clear's clock)
    wire       teof_beat = m_axis_tvalid && m_axis_tready && m_axis_teof;

    stereo_bm_core #(.MAX_WIDTH(MAX_WIDTH), .NDISP(NDISP), .BLOCK(BLOCK), .PREFILTER(PREFILTER),
                     .SUBPIXEL(SUBPIXEL), .DIM_W(DIM_W), .FIFO_DEPTH(FIFO_DEPTH), .FLUSH_WAIT(FLUSH_WAIT),
                     .INCREMENTAL(INCREMENTAL)) u_core (
        .clk(clk), .rst(rst),
        .s_axis_tdata(s_axis_tdata), .s_axis_tvalid(s_axis_tvalid), .s_axis_tready(s_axis_tready),
        .s_axis_tuser(s_axis_tuser), .s_axis_tlast(s_axis_tlast),
        .m_axis_tdata(m_axis_tdata), .m_axis_tvalid(m_axis_tvalid), .m_axis_tready(m_axis_tready),
        .m_axis_tuser(m_axis_tuser), .m_axis_tlast(m_axis_tlast), .m_axis_teof(m_axis_teof),
        .cfg_width(r_width[SBM_REG_WIDTH_VALUE_LSB +: DIM_W]), .cfg_height(r_height[SBM_REG_HEIGHT_VALUE_LSB +: DIM_W]),
        .cfg_cap(r_cap[SBM_REG_CAP_VALUE_LSB +: SBM_REG_CAP_VALUE_W]),
        .cfg_texture(r_texture[SBM_REG_TEXTURE_VALUE_LSB +: SBM_REG_TEXTURE_VALUE_W]),
        .cfg_uniqueness(r_uniq[SBM_REG_UNIQUENESS_VALUE_LSB +: SBM_REG_UNIQUENESS_VALUE_W]),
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

    // ---- AXI4-Lite writes: wr accepts (AWREADY, WREADY in the next clock), we is the handshake clock, in
    // which the register is written (address and data are held while valid), BVALID follows it
    wire        wr = s_axil_awvalid && s_axil_wvalid && !s_axil_bvalid && !s_axil_awready;
    wire        we = s_axil_awready;
    wire [11:0] waddr = {s_axil_awaddr[11:2], 2'b00};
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
    localparam [31:0] M_IRQ = (1 << SBM_REG_IRQ_ENABLE_FRAME_LSB) | (1 << SBM_REG_IRQ_ENABLE_FAULT_LSB);

    // ---- faults and interrupt causes (w1c)
    reg  [4:0] faults;
    reg  [1:0] irq_status;
    wire [31:0] wmask = {{8{s_axil_wstrb[3]}}, {8{s_axil_wstrb[2]}}, {8{s_axil_wstrb[1]}}, {8{s_axil_wstrb[0]}}};
    wire [31:0] w1c = s_axil_wdata & wmask;
    wire [4:0] fault_clear = (we && waddr == SBM_REG_FAULTS) ? w1c[SBM_REG_FAULTS_CFG_LSB +: 5] : 5'd0;
    wire [1:0] irq_clear = (we && waddr == SBM_REG_IRQ_STATUS) ?
                           {w1c[SBM_REG_IRQ_STATUS_FAULT_LSB], w1c[SBM_REG_IRQ_STATUS_FRAME_LSB]} : 2'd0;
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
            irq_status <= (irq_status & ~irq_clear) | {|(status_err & ~faults & ~(fault_clear | clear_r)), frame_done};
            irq <= |(irq_status & {r_irq_en[SBM_REG_IRQ_ENABLE_FAULT_LSB], r_irq_en[SBM_REG_IRQ_ENABLE_FRAME_LSB]});
        end
    end

    always @(posedge clk) begin
        if (rst) begin
            s_axil_awready <= 1'b0; s_axil_wready <= 1'b0; s_axil_bvalid <= 1'b0;
            r_width <= SBM_REG_WIDTH_RESET; r_height <= SBM_REG_HEIGHT_RESET; r_cap <= SBM_REG_CAP_RESET;
            r_texture <= SBM_REG_TEXTURE_RESET; r_uniq <= SBM_REG_UNIQUENESS_RESET; r_fb <= SBM_REG_FB_RESET;
            r_irq_en <= SBM_REG_IRQ_ENABLE_RESET;
        end else begin
            s_axil_awready <= wr;
            s_axil_wready  <= wr;
            if (we) s_axil_bvalid <= 1'b1;
            else if (s_axil_bready) s_axil_bvalid <= 1'b0;
            if (we) begin
                case (waddr)
                    SBM_REG_WIDTH:      r_width   <= merge(r_width, s_axil_wdata, s_axil_wstrb, M_WIDTH);
                    SBM_REG_HEIGHT:     r_height  <= merge(r_height, s_axil_wdata, s_axil_wstrb, M_HEIGHT);
                    SBM_REG_CAP:        r_cap     <= merge(r_cap, s_axil_wdata, s_axil_wstrb, M_CAP);
                    SBM_REG_TEXTURE:    r_texture <= merge(r_texture, s_axil_wdata, s_axil_wstrb, M_TEXTURE);
                    SBM_REG_UNIQUENESS: r_uniq    <= merge(r_uniq, s_axil_wdata, s_axil_wstrb, M_UNIQ);
                    SBM_REG_FB:         r_fb      <= merge(r_fb, s_axil_wdata, s_axil_wstrb, M_FB);
                    SBM_REG_IRQ_ENABLE: r_irq_en  <= merge(r_irq_en, s_axil_wdata, s_axil_wstrb, M_IRQ);
                    default: ;
                endcase
            end
        end
    end
    assign s_axil_bresp = 2'b00;

    // ---- AXI4-Lite reads: rd accepts (ARREADY in the next clock, the handshake), RVALID follows it
    wire        rd = s_axil_arvalid && !s_axil_rvalid && !s_axil_arready;
    wire [11:0] raddr = {s_axil_araddr[11:2], 2'b00};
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
            end
            SBM_REG_BUILD_WIDTH: rvalue[SBM_REG_BUILD_WIDTH_MAX_WIDTH_LSB +: SBM_REG_BUILD_WIDTH_MAX_WIDTH_W] =
                                 MAX_WIDTH[SBM_REG_BUILD_WIDTH_MAX_WIDTH_W-1:0];
            SBM_REG_WIDTH:      rvalue = r_width;
            SBM_REG_HEIGHT:     rvalue = r_height;
            SBM_REG_CAP:        rvalue = r_cap;
            SBM_REG_TEXTURE:    rvalue = r_texture;
            SBM_REG_UNIQUENESS: rvalue = r_uniq;
            SBM_REG_FB:         rvalue = r_fb;
            SBM_REG_STATUS:     rvalue[SBM_REG_STATUS_BUSY_LSB] = busy;
            SBM_REG_FAULTS:     rvalue[SBM_REG_FAULTS_CFG_LSB +: 5] = faults;
            SBM_REG_IRQ_ENABLE: rvalue = r_irq_en;
            SBM_REG_IRQ_STATUS: begin
                rvalue[SBM_REG_IRQ_STATUS_FRAME_LSB] = irq_status[0];
                rvalue[SBM_REG_IRQ_STATUS_FAULT_LSB] = irq_status[1];
            end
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
    wire unused = &{1'b0, s_axil_awprot, s_axil_arprot, s_axil_awaddr[1:0], s_axil_araddr[1:0]};
    /* verilator lint_on UNUSEDSIGNAL */
endmodule
`default_nettype wire
