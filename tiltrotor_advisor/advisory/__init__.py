"""advisory"""
