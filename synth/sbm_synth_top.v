// sbm_synth_top: synthesis-only wrapper (bench/, not part of the core) for `make synth`. It puts
// stereo_bm_core between two register stages on every input and output, as the core sits in a system
// between other logic, so that nextpnr's Fmax is the core's register-to-register speed and not the delay
// from the package pins, which are spread around the die, to logic placed anywhere.
// The obstacle settings, minDisparity and the left-right check's (130 bits) would need more pins than the package has: they come from a shift
// register loaded one bit a clock (obs_ser_in while obs_ser_en), like settings registers written by a CPU;
// the 128-bit record data leave registered, then folded by XOR to 16 pins after a second register stage,
// so that every record bit stays live.
`default_nettype none
module sbm_synth_top #(
    parameter integer MAX_WIDTH = 640,
    parameter integer NDISP     = 64,
    parameter integer BLOCK     = 9,
    parameter integer PREFILTER = 1,
    parameter integer PREFILTER_SIZE = 9,
    parameter integer INCREMENTAL = 1,
    parameter integer NBANDS    = 8,
    parameter integer MIN_DISP_MAX = 0,
    parameter integer MIN_DISP_MIN = 0,
    parameter integer LR_CHECK  = 0
) (
    input  wire        clk,
    input  wire        rst,
    input  wire        obs_ser_in,
    input  wire        obs_ser_en,
    output wire        m_axis_tnear,
    output wire [15:0] m_rec_fold,
    output wire        m_rec_tvalid,
    input  wire        m_rec_tready,
    output wire        m_rec_tlast,
    output wire        rec_drop,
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
    input  wire [11:0] cfg_width,
    input  wire [11:0] cfg_height,
    input  wire [5:0]  cfg_cap,
    input  wire [15:0] cfg_texture,
    input  wire [7:0]  cfg_uniqueness,
    input  wire [23:0] cfg_fb,
    input  wire        err_clear,
    output wire [4:0]  status_err,
    output wire        busy
);
    localparam integer IW = 16 + 3 + 1 + 12 + 12 + 6 + 16 + 8 + 24 + 1 + 1;   // inputs, rst included
    localparam integer OW = 1 + 32 + 3 + 5 + 1;                               // outputs
    localparam integer SW = 16 + 24 + 6 * 12 + 9 + 1 + 8;                     // obstacle settings, minD, LR
    reg  [IW-1:0] in1, in2;
    reg  [OW-1:0] out1, out2;
    wire [OW-1:0] core_out;
    reg  [SW-1:0] obs_cfg;
    reg  [2:0]    oin1, oin2;             // obs_ser_in, obs_ser_en, m_rec_tready
    wire [127:0]  rec_data;
    wire          rec_valid, rec_last, rec_drop_c, near_c;
    reg  [131:0]  rout1;
    reg  [19:0]   rout2;
    function [15:0] fold(input [127:0] v);
        integer i;
        begin
            fold = 16'd0;
            for (i = 0; i < 8; i = i + 1) fold = fold ^ v[16 * i +: 16];
        end
    endfunction
    always @(posedge clk) begin
        in1  <= {rst, s_axis_tdata, s_axis_tvalid, s_axis_tuser, s_axis_tlast, m_axis_tready, cfg_width,
                 cfg_height, cfg_cap, cfg_texture, cfg_uniqueness, cfg_fb, err_clear};
        in2  <= in1;
        out1 <= core_out;
        out2 <= out1;
        oin1 <= {obs_ser_in, obs_ser_en, m_rec_tready};
        oin2 <= oin1;
        if (oin2[1]) obs_cfg <= {obs_cfg[SW-2:0], oin2[2]};
        rout1 <= {near_c, rec_valid, rec_last, rec_drop_c, rec_data};
        rout2 <= {rout1[131:128], fold(rout1[127:0])};
    end
    assign {s_axis_tready, m_axis_tdata, m_axis_tvalid, m_axis_tuser, m_axis_tlast, status_err, busy} = out2;
    assign {m_axis_tnear, m_rec_tvalid, m_rec_tlast, rec_drop, m_rec_fold} = rout2;

    wire        c_rst = in2[IW-1];
    wire [15:0] c_tdata = in2[IW-2 -: 16];
    wire        c_tvalid = in2[IW-18], c_tuser = in2[IW-19], c_tlast = in2[IW-20], c_oready = in2[IW-21];
    wire [11:0] c_w = in2[IW-22 -: 12], c_h = in2[IW-34 -: 12];
    wire [5:0]  c_cap = in2[IW-46 -: 6];
    wire [15:0] c_tex = in2[IW-52 -: 16];
    wire [7:0]  c_uq = in2[IW-68 -: 8];
    wire [23:0] c_fb = in2[IW-76 -: 24];
    wire        c_clr = in2[0];

    stereo_bm_core #(.MAX_WIDTH(MAX_WIDTH), .NDISP(NDISP), .BLOCK(BLOCK), .PREFILTER(PREFILTER),
                     .PREFILTER_SIZE(PREFILTER_SIZE), .INCREMENTAL(INCREMENTAL), .NBANDS(NBANDS), .MIN_DISP_MAX(MIN_DISP_MAX),
                     .MIN_DISP_MIN(MIN_DISP_MIN), .LR_CHECK(LR_CHECK)) u_core (
        .clk(clk), .rst(c_rst),
        .m_axis_tnear(near_c), .m_rec_tdata(rec_data), .m_rec_tvalid(rec_valid), .m_rec_tready(oin2[0]),
        .m_rec_tlast(rec_last), .rec_drop(rec_drop_c),
        .cfg_near(obs_cfg[15:0]), .cfg_min_pixels(obs_cfg[39:16]), .cfg_roi_x0(obs_cfg[51:40]),
        .cfg_roi_y0(obs_cfg[63:52]), .cfg_roi_x1(obs_cfg[75:64]), .cfg_roi_y1(obs_cfg[87:76]),
        .cfg_query_x(obs_cfg[99:88]), .cfg_query_y(obs_cfg[111:100]), .cfg_min_disp(obs_cfg[120:112]), .cfg_lr_on(obs_cfg[121]),
        .cfg_lr_max(obs_cfg[129:122]),
        .s_axis_tdata(c_tdata), .s_axis_tvalid(c_tvalid), .s_axis_tready(core_out[OW-1]),
        .s_axis_tuser(c_tuser), .s_axis_tlast(c_tlast),
        .m_axis_tdata(core_out[OW-2 -: 32]), .m_axis_tvalid(core_out[8]), .m_axis_tready(c_oready),
        .m_axis_tuser(core_out[7]), .m_axis_tlast(core_out[6]),
        .cfg_width(c_w), .cfg_height(c_h), .cfg_cap(c_cap), .cfg_texture(c_tex), .cfg_uniqueness(c_uq),
        .cfg_fb(c_fb), .err_clear(c_clr), .status_err(core_out[5:1]), .busy(core_out[0]));
endmodule
`default_nettype wire

// sbm_synth_axil_top: the same for stereo_bm_axil (the AXI4-Lite top), two register stages on every port,
// so that `make synth CONFIG=A-axil` against CONFIG=A gives the register interface's cost and its Fmax.
`default_nettype none
module sbm_synth_axil_top #(
    parameter integer MAX_WIDTH = 640,
    parameter integer NDISP     = 64,
    parameter integer BLOCK     = 9,
    parameter integer PREFILTER = 1,
    parameter integer INCREMENTAL = 1,
    parameter integer NBANDS    = 8,
    parameter integer MIN_DISP_MAX = 0
) (
    input  wire        clk,
    input  wire [92:0] pins_in,      // m_rec_tready, rst, the AXI4-Lite master's signals, s_axis_*, m_axis_tready
    output wire [97:0] pins_out      // m_axis_tnear, m_rec_tvalid, m_rec_tlast, the record data folded to 16
                                     // bits (as in sbm_synth_top), the AXI4-Lite slave's signals,
                                     // s_axis_tready, m_axis_*, irq
);
    reg [92:0] in1, in2;
    reg [78:0] out1, out2;
    wire [78:0] top_out;
    wire [127:0] rec_data;
    wire         rec_valid, rec_last, near_c;
    reg  [130:0] rout1;
    reg  [18:0]  rout2;
    integer i;
    reg  [15:0]  folded;
    always @(*) begin
        folded = 16'd0;
        for (i = 0; i < 8; i = i + 1) folded = folded ^ rout1[16 * i +: 16];
    end
    always @(posedge clk) begin
        in1 <= pins_in;  in2 <= in1;
        out1 <= top_out; out2 <= out1;
        rout1 <= {near_c, rec_valid, rec_last, rec_data};
        rout2 <= {rout1[130:128], folded};
    end
    assign pins_out = {rout2, out2};
    stereo_bm_axil #(.MAX_WIDTH(MAX_WIDTH), .NDISP(NDISP), .BLOCK(BLOCK), .PREFILTER(PREFILTER),
                     .INCREMENTAL(INCREMENTAL), .NBANDS(NBANDS), .MIN_DISP_MAX(MIN_DISP_MAX)) u_top (
        .clk(clk), .rst(in2[91]),
        .s_axil_awaddr(in2[90:79]), .s_axil_awprot(in2[78:76]), .s_axil_awvalid(in2[75]),
        .s_axil_awready(top_out[78]),
        .s_axil_wdata(in2[74:43]), .s_axil_wstrb(in2[42:39]), .s_axil_wvalid(in2[38]), .s_axil_wready(top_out[77]),
        .s_axil_bresp(top_out[76:75]), .s_axil_bvalid(top_out[74]), .s_axil_bready(in2[37]),
        .s_axil_araddr(in2[36:25]), .s_axil_arprot(in2[24:22]), .s_axil_arvalid(in2[21]),
        .s_axil_arready(top_out[73]),
        .s_axil_rdata(top_out[72:41]), .s_axil_rresp(top_out[40:39]), .s_axil_rvalid(top_out[38]),
        .s_axil_rready(in2[20]),
        .s_axis_tdata(in2[19:4]), .s_axis_tvalid(in2[3]), .s_axis_tready(top_out[37]), .s_axis_tuser(in2[2]),
        .s_axis_tlast(in2[1]),
        .m_axis_tdata(top_out[36:5]), .m_axis_tvalid(top_out[4]), .m_axis_tready(in2[0]),
        .m_axis_tuser(top_out[3]), .m_axis_tlast(top_out[2]), .m_axis_teof(top_out[1]), .irq(top_out[0]),
        .m_axis_tnear(near_c), .m_rec_tdata(rec_data), .m_rec_tvalid(rec_valid), .m_rec_tready(in2[92]),
        .m_rec_tlast(rec_last));
endmodule
`default_nettype wire
