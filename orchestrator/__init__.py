"""The master side: builds FMUs, couples them through FMI, runs scenarios."""
