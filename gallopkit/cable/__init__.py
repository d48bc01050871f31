"""The taut cable and its devices, as theory: the string's exact and asymptotic modes, the damper
laws (point impedances), the modes with any devices, and the modal basis the galloping system
is built on (the :class:`~gallopkit.cable.basis.Frame` protocol). No study parameters here:
functions of numbers, arrays and :class:`~gallopkit.cable.dampers.Device` records."""
