# firmware: portable logic built for the host here (unit tests), and the MCU image built
# as an external project with the arm-none-eabi toolchain (issue: firmware).
