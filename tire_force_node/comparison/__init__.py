"""
Models compared on bags against a reference, one bag or a fleet (``tire_force_compare``).

``bag_comparison`` (one bag's work: inputs paired, every model evaluated, its small tables),
``metrics`` (error sums, linear region), ``peaks`` (pure-slip peaks: searched, or on a grid
with a bound), ``decimate`` (plot data of fixed size), ``truth`` (estimated inputs against a
simulated truth), ``summary`` (a bag's tables, merged over bags), ``fleet`` (many bags in
processes or on Dask, resumable), ``report`` (report.md, CSV, JSON, plots), ``model_spec``
(a model as sent to a worker) and ``compare`` (the command line). Against the forces
observed from the car's motion (``--reference observed``): ``observed`` (the instants and
the balance a model's wheel forces go through), ``observed_bag`` (their reader, also the
fit's), ``observed_compare`` (a bag's tables, merged) and ``observed_report``.
May import ``models``, ``paper``, ``messages``, ``common``, ``bag`` and ``estimation`` (the
car's params file and joint reader); no ROS.

>>> from tire_force_node.comparison import summarize, load_bag
"""

from tire_force_node.comparison.bag_comparison import load_bag, summarize

__all__ = ['load_bag', 'summarize']
