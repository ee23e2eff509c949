cmake_minimum_required(VERSION 3.25)
project(cathlab_firmware C CXX ASM)
