// core_probe: simulation-only wrapper of stereo_bm_core for debugging runs (tb/runner.py uses it as the
// beat mode's toplevel when a run writes a waveform or plants a fault). Its ports are the core's, so the
// cocotb testbench (tb/bench.py) drives it unchanged; inside, sbm_probe adds the annotation signals of
// the waveform and the test-only fault on the output data (see tb/hdl/sbm_probe.v).
// Parameters: the core's (documented in rtl/stereo_bm_core.v), and EXP_AW, the address bits of the
// probe's expected-beat memory (the run's output beats, all frames).
`default_nettype none
module core_probe #(
    parameter integer MAX_WIDTH  = 640,
    parameter integer NDISP      = 64,
    parameter integer BLOCK      = 9,
    parameter integer PREFILTER  = 1,
    parameter integer PREFILTER_SIZE = 9,
    parameter integer SUBPIXEL   = 1,
    parameter integer DIM_W      = 12,
    parameter integer FIFO_DEPTH = 32,
    parameter integer FLUSH_WAIT = 16,
    parameter integer INCREMENTAL = 1,
    parameter integer NBANDS     = 8,
    parameter integer MIN_DISP_MAX = 0,
    parameter integer MIN_DISP_MIN = 0,
    parameter integer LR_CHECK   = 0,
    parameter integer EXP_AW     = 21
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
    output wire             m_axis_teof,
    output wire             m_axis_tnear,
    output wire [127:0]     m_rec_tdata,
    output wire             m_rec_tvalid,
    input  wire             m_rec_tready,
    output wire             m_rec_tlast,
    input  wire [DIM_W-1:0] cfg_width,
    input  wire [DIM_W-1:0] cfg_height,
    input  wire [5:0]       cfg_cap,
    input  wire [15:0]      cfg_texture,
    input  wire [7:0]       cfg_uniqueness,
    input  wire [23:0]      cfg_fb,
    input  wire [8:0]       cfg_min_disp,
    input  wire             cfg_lr_on,
    input  wire [7:0]       cfg_lr_max,
    input  wire [15:0]      cfg_near,
    input  wire [23:0]      cfg_min_pixels,
    input  wire [DIM_W-1:0] cfg_roi_x0,
    input  wire [DIM_W-1:0] cfg_roi_y0,
    input  wire [DIM_W-1:0] cfg_roi_x1,
    input  wire [DIM_W-1:0] cfg_roi_y1,
    input  wire [DIM_W-1:0] cfg_query_x,
    input  wire [DIM_W-1:0] cfg_query_y,
    input  wire             err_clear,
    output wire [4:0]       status_err,
    output wire             rec_drop,
    output wire             busy
);
    wire [31:0] core_data;
    stereo_bm_core #(.MAX_WIDTH(MAX_WIDTH), .NDISP(NDISP), .BLOCK(BLOCK), .PREFILTER(PREFILTER),
                     .PREFILTER_SIZE(PREFILTER_SIZE),
                     .SUBPIXEL(SUBPIXEL), .DIM_W(DIM_W), .FIFO_DEPTH(FIFO_DEPTH), .FLUSH_WAIT(FLUSH_WAIT),
                     .INCREMENTAL(INCREMENTAL), .NBANDS(NBANDS), .MIN_DISP_MAX(MIN_DISP_MAX),
                     .MIN_DISP_MIN(MIN_DISP_MIN), .LR_CHECK(LR_CHECK)) dut (
        .clk(clk), .rst(rst),
        .s_axis_tdata(s_axis_tdata), .s_axis_tvalid(s_axis_tvalid), .s_axis_tready(s_axis_tready),
        .s_axis_tuser(s_axis_tuser), .s_axis_tlast(s_axis_tlast),
        .m_axis_tdata(core_data), .m_axis_tvalid(m_axis_tvalid), .m_axis_tready(m_axis_tready),
        .m_axis_tuser(m_axis_tuser), .m_axis_tlast(m_axis_tlast), .m_axis_teof(m_axis_teof),
        .m_axis_tnear(m_axis_tnear), .m_rec_tdata(m_rec_tdata), .m_rec_tvalid(m_rec_tvalid),
        .m_rec_tready(m_rec_tready), .m_rec_tlast(m_rec_tlast),
        .cfg_near(cfg_near), .cfg_min_pixels(cfg_min_pixels), .cfg_roi_x0(cfg_roi_x0), .cfg_roi_y0(cfg_roi_y0),
        .cfg_roi_x1(cfg_roi_x1), .cfg_roi_y1(cfg_roi_y1), .cfg_query_x(cfg_query_x), .cfg_query_y(cfg_query_y),
        .rec_drop(rec_drop),
        .cfg_width(cfg_width), .cfg_height(cfg_height), .cfg_cap(cfg_cap), .cfg_texture(cfg_texture),
        .cfg_uniqueness(cfg_uniqueness), .cfg_fb(cfg_fb), .cfg_min_disp(cfg_min_disp), .cfg_lr_on(cfg_lr_on), .cfg_lr_max(cfg_lr_max),
        .err_clear(err_clear), .status_err(status_err),
        .busy(busy));

    sbm_probe #(.EXP_AW(EXP_AW), .NDISP(NDISP), .BLOCK(BLOCK), .PREFILTER(PREFILTER), .PREFILTER_SIZE(PREFILTER_SIZE),
                .INCREMENTAL(INCREMENTAL), .LR_CHECK(LR_CHECK), .MIN_DISP_MIN(MIN_DISP_MIN)) probe (
        .clk(clk), .rst(rst),
        .s_valid(s_axis_tvalid), .s_ready(s_axis_tready), .s_user(s_axis_tuser), .s_last(s_axis_tlast),
        .m_data_core(core_data), .m_valid(m_axis_tvalid), .m_ready(m_axis_tready), .m_user(m_axis_tuser),
        .m_last(m_axis_tlast),
        .st_step(dut.st_step), .st_valid(dut.st_valid), .st_start(dut.st_start), .st_old(dut.st_old),
        .desc_w({{(16 - DIM_W){1'b0}}, dut.desc_w}), .desc_push(dut.desc_push), .sad(dut.sad),
        .m_data(m_axis_tdata));
endmodule
`default_nettype wire
